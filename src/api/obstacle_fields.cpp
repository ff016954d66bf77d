#include "api/obstacle_fields.h"

#include "api/request_fields.h"
#include "roadmap/obstacle_shapes.h"

namespace roadmap {

using nlohmann::json;

namespace {

// Sizes: positive and within 100 m (anything larger is a unit mistake).
double positiveSize(const json& j, const std::string& path) {
  double v = finiteNumber(j, path, 0.0, 100.0);
  if (!(v > 0)) invalid("invalid_field", path + " must be positive");
  return v;
}

}  // namespace

std::shared_ptr<const Obstacle> parseSphereObstacle(const json& o, const std::string& p, ObstacleBudget&) {
  expectObject(o, p, {"type", "center", "radius"});
  Eigen::Vector3d c = pointField(requireField(o, p, "center"), p + ".center");
  return std::make_shared<Sphere>(c, positiveSize(requireField(o, p, "radius"), p + ".radius"));
}

std::shared_ptr<const Obstacle> parseBoxObstacle(const json& o, const std::string& p, ObstacleBudget&) {
  expectObject(o, p, {"type", "center", "half_extents", "rotation"});
  Eigen::Vector3d c = pointField(requireField(o, p, "center"), p + ".center");
  const json& h = requireField(o, p, "half_extents");
  if (!h.is_array() || h.size() != 3) invalid("invalid_field", p + ".half_extents must be an array of 3 numbers");
  Eigen::Vector3d half;
  for (int k = 0; k < 3; ++k) half[k] = positiveSize(h[k], p + ".half_extents[" + std::to_string(k) + "]");
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (const json* r = field(o, "rotation"); r && !r->is_null()) {
    const std::string rp = p + ".rotation";
    if (!r->is_array() || r->size() != 4) invalid("invalid_field", rp + " must be a quaternion [w, x, y, z]");
    double v[4];
    for (int k = 0; k < 4; ++k) v[k] = finiteNumber((*r)[k], rp + "[" + std::to_string(k) + "]", -1e3, 1e3);
    q = Eigen::Quaterniond(v[0], v[1], v[2], v[3]);
    if (!(q.norm() > 1e-9)) invalid("invalid_field", rp + " must be a nonzero quaternion [w, x, y, z]");
    q.normalize();
  }
  return std::make_shared<Box>(c, half, q);
}

std::shared_ptr<const Obstacle> parseCapsuleObstacle(const json& o, const std::string& p, ObstacleBudget&) {
  expectObject(o, p, {"type", "a", "b", "radius"});
  Eigen::Vector3d a = pointField(requireField(o, p, "a"), p + ".a");
  Eigen::Vector3d b = pointField(requireField(o, p, "b"), p + ".b");
  return std::make_shared<Capsule>(a, b, positiveSize(requireField(o, p, "radius"), p + ".radius"));
}

std::shared_ptr<const Obstacle> parsePointsObstacle(const json& o, const std::string& p, ObstacleBudget& budget) {
  expectObject(o, p, {"type", "points", "radius"});
  const json& pts = requireField(o, p, "points");
  if (!pts.is_array()) invalid("invalid_field", p + ".points must be an array of [x, y, z] points");
  if (pts.size() > budget.points_left)
    invalid("too_many_points", p + ".points brings the query's cloud points to " +
                                   std::to_string(budget.max_points - budget.points_left + pts.size()) +
                                   ", at most " + std::to_string(budget.max_points) + " are accepted");
  budget.points_left -= pts.size();
  double radius = positiveSize(requireField(o, p, "radius"), p + ".radius");
  if (pts.empty()) return nullptr;
  std::vector<Eigen::Vector3d> cloud;
  cloud.reserve(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) cloud.push_back(pointField(pts[i], p + ".points[" + std::to_string(i) + "]"));
  return std::make_shared<PointCloud>(std::move(cloud), radius);
}

}  // namespace roadmap
