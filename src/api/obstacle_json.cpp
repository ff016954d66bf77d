// Obstacles of a request, parsed through a table keyed by "type".
#include <algorithm>
#include <string>
#include <vector>

#include "request_fields.h"
#include "roadmap/api/request.h"
#include "roadmap/collision/cloud_downsample.h"
#include "roadmap/collision/obstacle_shapes.h"

namespace roadmap {

using nlohmann::json;

namespace {

// What one request (or scene) may still spend on point clouds, and how its clouds build their fields:
// field.max_bytes is what all of its fields may hold together, field.deadline when reading must stop.
struct ObstacleBudget {
  size_t points_left = 0;
  size_t max_points = 0;
  DistanceFieldOptions field;
  size_t field_bytes_left = 0;
};

void checkDeadline(const ObstacleBudget& budget) {
  if (budget.field.deadline.expired())
    invalid(ErrorCode::DeadlineExceeded, budget.field.deadline.cancelled()
                                             ? clientClosedMessage("the request was not read")
                                             : "the request's deadline passed while its obstacles were read");
}

// options.voxel_size of a cloud: the limits of docs/http.md.
constexpr double kMinVoxelSize = 1e-4, kMaxVoxelSize = 1.0;

// One obstacle kind of the API. `fields` are its keys besides "type"; `parse` reads an
// object already known to have only those keys (path: "obstacles[k]" for messages) and
// may return nullptr for an obstacle that is nowhere (an empty cloud).
// A new kind is a row here and a class implementing Obstacle (roadmap/collision/obstacles.h).
struct ObstacleKind {
  const char* type;
  std::vector<const char*> fields;
  std::shared_ptr<const Obstacle> (*parse)(const json& o, const std::string& path, ObstacleBudget& budget);
};

// Sizes: positive and within 100 m (anything larger is a unit mistake).
double positiveSize(const json& j, const std::string& path) {
  double v = finiteNumber(j, path, 0.0, 100.0);
  if (!(v > 0)) invalid(path + " must be positive");
  return v;
}

std::shared_ptr<const Obstacle> parseSphere(const json& o, const std::string& p, ObstacleBudget&) {
  Eigen::Vector3d c = pointField(requireField(o, p, "center"), p + ".center");
  return std::make_shared<Sphere>(c, positiveSize(requireField(o, p, "radius"), p + ".radius"));
}

// The quaternion [w, x, y, z] is normalized; absent or null is the identity.
Eigen::Quaterniond rotationField(const json* r, const std::string& rp) {
  if (!r || r->is_null()) return Eigen::Quaterniond::Identity();
  if (!r->is_array() || r->size() != 4) invalid(rp + " must be a quaternion [w, x, y, z]");
  double v[4];
  for (int k = 0; k < 4; ++k) v[k] = finiteNumber((*r)[k], rp + "[" + std::to_string(k) + "]", -1e3, 1e3);
  Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
  if (!(q.norm() > 1e-9)) invalid(rp + " must be a nonzero quaternion [w, x, y, z]");
  return q.normalized();
}

std::shared_ptr<const Obstacle> parseBox(const json& o, const std::string& p, ObstacleBudget&) {
  Eigen::Vector3d c = pointField(requireField(o, p, "center"), p + ".center");
  const json& h = requireField(o, p, "half_extents");
  if (!h.is_array() || h.size() != 3) invalid(p + ".half_extents must be an array of 3 numbers");
  Eigen::Vector3d half;
  for (int k = 0; k < 3; ++k) half[k] = positiveSize(h[k], p + ".half_extents[" + std::to_string(k) + "]");
  return std::make_shared<Box>(c, half, rotationField(field(o, "rotation"), p + ".rotation"));
}

std::shared_ptr<const Obstacle> parseCapsule(const json& o, const std::string& p, ObstacleBudget&) {
  Eigen::Vector3d a = pointField(requireField(o, p, "a"), p + ".a");
  Eigen::Vector3d b = pointField(requireField(o, p, "b"), p + ".b");
  return std::make_shared<Capsule>(a, b, positiveSize(requireField(o, p, "radius"), p + ".radius"));
}

// pointField, with the path (for messages) built only for a point it refuses.
template <class Path>
Eigen::Vector3d readPoint(const json& j, Path&& path) {
  Eigen::Vector3d v;
  if (j.is_array() && j.size() == 3) {
    int k = 0;
    for (; k < 3 && j[k].is_number(); ++k) {
      v[k] = j[k].get<double>();
      if (!(v[k] >= -1000.0 && v[k] <= 1000.0)) break;  // also NaN
    }
    if (k == 3) return v;
  }
  return pointField(j, path());
}

// `count` points take from the request's budget; then radius and voxel_size are read from `o`.
void takePoints(size_t count, const json& o, const std::string& p, ObstacleBudget& budget, double* radius,
                double* voxel) {
  if (count > budget.points_left)
    invalid(ErrorCode::TooManyPoints, p + ".points brings the cloud points of the request to " +
                                          std::to_string(budget.max_points - budget.points_left + count) +
                                          ", at most " + std::to_string(budget.max_points) + " are accepted");
  budget.points_left -= count;
  *radius = positiveSize(requireField(o, p, "radius"), p + ".radius");
  *voxel = 0;
  if (const json* v = field(o, "voxel_size"); v && !v->is_null()) {
    *voxel = finiteNumber(*v, p + ".voxel_size", kMinVoxelSize, kMaxVoxelSize);
  }
}

// With voxel_size the cloud is the input's points nearest the centres of their voxels, one per voxel
// (docs/obstacles.md).
std::shared_ptr<const Obstacle> finishCloud(std::vector<Eigen::Vector3d> cloud, double radius, double voxel,
                                            ObstacleBudget& budget) {
  if (cloud.empty()) return nullptr;
  // A repeated point costs a distance each time it is met and changes nothing.
  cloud = voxel > 0 ? downsampleToVoxels(std::move(cloud), voxel) : withoutDuplicates(std::move(cloud));
  DistanceFieldOptions field = budget.field;
  field.max_bytes = budget.field_bytes_left;
  auto out = std::make_shared<PointCloud>(std::move(cloud), radius, field);
  if (out->field()) budget.field_bytes_left -= std::min(budget.field_bytes_left, out->field()->bytes());
  checkDeadline(budget);
  return out;
}

// An empty point list is valid: nothing to avoid (nullptr).
std::shared_ptr<const Obstacle> parsePoints(const json& o, const std::string& p, ObstacleBudget& budget) {
  const json& pts = requireField(o, p, "points");
  if (!pts.is_array()) invalid(p + ".points must be an array of [x, y, z] points");
  double radius = 0, voxel = 0;
  takePoints(pts.size(), o, p, budget, &radius, &voxel);
  if (pts.empty()) return nullptr;
  std::vector<Eigen::Vector3d> cloud;
  cloud.reserve(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    if (i % 4096 == 0) checkDeadline(budget);
    cloud.push_back(readPoint(pts[i], [&] { return p + ".points[" + std::to_string(i) + "]"; }));
  }
  return finishCloud(std::move(cloud), radius, voxel, budget);
}

const ObstacleKind kObstacleKinds[] = {{"sphere", {"center", "radius"}, parseSphere},
                                       {"box", {"center", "half_extents", "rotation"}, parseBox},
                                       {"capsule", {"a", "b", "radius"}, parseCapsule},
                                       {"points", {"points", "radius", "voxel_size"}, parsePoints}};

// "a", "a" or "b", "a", "b" or "c"
std::string typeList() {
  std::string out;
  const size_t n = std::size(kObstacleKinds);
  for (size_t i = 0; i < n; ++i)
    out += (i == 0 ? "" : i + 1 == n ? " or " : ", ") + std::string("\"") + kObstacleKinds[i].type + "\"";
  return out;
}

std::vector<std::string> fieldsOf(const ObstacleKind* kind) {
  std::vector<std::string> names = {"type"};
  for (const ObstacleKind& k : kObstacleKinds)
    if (!kind || &k == kind) names.insert(names.end(), k.fields.begin(), k.fields.end());
  return names;
}

std::shared_ptr<const Obstacle> parseObstacle(const json& o, const std::string& p, ObstacleBudget& budget) {
  expectObjectOf(o, p, fieldsOf(nullptr));  // keys no kind has are unknown whatever the type
  const json& type = requireField(o, p, "type");
  const ObstacleKind* kind = nullptr;
  for (const ObstacleKind& k : kObstacleKinds)
    if (type.is_string() && type.get<std::string>() == k.type) kind = &k;
  if (!kind) invalid(p + ".type must be " + typeList());
  expectObjectOf(o, p, fieldsOf(kind));
  return kind->parse(o, p, budget);
}

}  // namespace

DistanceFieldOptions fieldOptionsFor(const Roadmap& rm, const EngineLimits& limits, double arm_radius,
                                     const Deadline& deadline, ThreadPool* pool) {
  DistanceFieldOptions o;
  o.deadline = deadline;
  o.pool = pool;
  if (limits.field_max_bytes == 0) return o;  // no field
  // Tips fill the box; the backbone's other points stay near it (a query beyond the field falls
  // back to the tree, so the margin only decides how often that happens).
  const double margin = 0.05 + arm_radius;
  o.region = Eigen::AlignedBox3d(rm.record().bbox_min.array() - margin, rm.record().bbox_max.array() + margin);
  o.voxel_size = limits.field_voxel_size;
  o.max_bytes = limits.field_max_bytes;
  o.arm_radius = arm_radius;
  return o;
}

ObstacleList parseObstacles(const json* j, size_t max_obstacles, size_t max_points, const DistanceFieldOptions& field,
                            DecodedCloud* first) {
  ObstacleList out;
  ObstacleBudget budget{max_points, max_points, field, field.region.isEmpty() ? 0 : field.max_bytes};
  if (first) {
    checkDeadline(budget);
    double radius = 0, voxel = 0;
    takePoints(first->points.size(), *first->fields, first->path, budget, &radius, &voxel);
    if (auto ob = finishCloud(std::move(first->points), radius, voxel, budget)) out.push_back(std::move(ob));
  }
  if (!j || j->is_null()) return out;
  if (!j->is_array()) invalid("obstacles must be an array");
  if (j->size() + (first ? 1 : 0) > max_obstacles)
    invalid(ErrorCode::TooManyObstacles,
            "obstacles holds " + std::to_string(j->size()) + " entries, at most " + std::to_string(max_obstacles));
  for (size_t k = 0; k < j->size(); ++k) {
    checkDeadline(budget);
    if (auto ob = parseObstacle((*j)[k], "obstacles[" + std::to_string(k) + "]", budget)) out.push_back(std::move(ob));
  }
  return out;
}

}  // namespace roadmap
