#include "shapes.h"

#include <cmath>
#include <stdexcept>

#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/util/command_line.h"

namespace roadmap::bench {

using nlohmann::json;

namespace {

constexpr size_t kPointsPerSphere = 2000;

json vec(const Eigen::Vector3d& v) { return json::array({v[0], v[1], v[2]}); }

// A uniformly distributed rotation (Shoemake's method), [w, x, y, z].
Eigen::Quaterniond randomRotation(SplitMix64& rng) {
  double u1 = rng.unit(), u2 = 2 * M_PI * rng.unit(), u3 = 2 * M_PI * rng.unit();
  double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(b * std::cos(u3), a * std::sin(u2), a * std::cos(u2), b * std::sin(u3));
}

// n points spread evenly over the sphere (Fibonacci lattice).
void surfacePoints(const SphereSpec& s, size_t n, std::vector<Eigen::Vector3d>& out) {
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (size_t k = 0; k < n; ++k) {
    double z = 1.0 - (2.0 * k + 1.0) / n, r = std::sqrt(std::max(0.0, 1.0 - z * z)), a = golden * k;
    out.push_back(s.center + s.radius * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), z));
  }
}

void addCloud(CaseObstacles& out, std::vector<Eigen::Vector3d> pts, double radius, const DistanceFieldOptions& field) {
  json arr = json::array();
  for (const Eigen::Vector3d& p : pts) arr.push_back(vec(p));
  out.json.push_back({{"type", "points"}, {"points", arr}, {"radius", radius}});
  out.points += pts.size();
  out.list.push_back(std::make_shared<PointCloud>(std::move(pts), radius, field));
}

}  // namespace

ObstacleKind parseObstacleKind(const std::string& name) {
  if (name == "sphere") return ObstacleKind::Sphere;
  if (name == "box") return ObstacleKind::Box;
  if (name == "capsule") return ObstacleKind::Capsule;
  if (name == "points") return ObstacleKind::Points;
  throw UsageError("--obstacle-kind takes sphere, box, capsule, points; got " + name);
}

const char* kindName(ObstacleKind kind) {
  switch (kind) {
    case ObstacleKind::Sphere:
      return "sphere";
    case ObstacleKind::Box:
      return "box";
    case ObstacleKind::Capsule:
      return "capsule";
    case ObstacleKind::Points:
      return "points";
  }
  return "sphere";
}

CaseObstacles caseObstacles(const BenchCase& c, ObstacleKind kind, size_t cloud_points, uint64_t seed, size_t index,
                            const DistanceFieldOptions& field) {
  CaseObstacles out;
  out.json = json::array();
  SplitMix64 rng(seed * 0x100000001B3ull + index);
  if (kind == ObstacleKind::Points && cloud_points > 0) {
    double area = 0;
    for (const SphereSpec& s : c.spheres) area += 4 * M_PI * s.radius * s.radius;
    std::vector<Eigen::Vector3d> pts;
    for (size_t k = 0; k < c.spheres.size(); ++k) {
      const SphereSpec& s = c.spheres[k];
      size_t n = k + 1 == c.spheres.size() ? cloud_points - pts.size()
                                           : static_cast<size_t>(cloud_points * 4 * M_PI * s.radius * s.radius / area);
      surfacePoints(s, n, pts);
    }
    addCloud(out, std::move(pts), std::sqrt(area / cloud_points), field);
    return out;
  }
  for (const SphereSpec& s : c.spheres) {
    const double R = s.radius;
    if (kind == ObstacleKind::Sphere) {
      out.list.push_back(std::make_shared<Sphere>(s.center, R));
      out.json.push_back({{"type", "sphere"}, {"center", vec(s.center)}, {"radius", R}});
    } else if (kind == ObstacleKind::Box) {
      Eigen::Quaterniond q = randomRotation(rng);
      Eigen::Vector3d half = Eigen::Vector3d::Constant(R * std::cbrt(M_PI / 6));  // the sphere's volume
      out.list.push_back(std::make_shared<Box>(s.center, half, q));
      out.json.push_back({{"type", "box"},
                          {"center", vec(s.center)},
                          {"half_extents", vec(half)},
                          {"rotation", {q.w(), q.x(), q.y(), q.z()}}});
    } else if (kind == ObstacleKind::Capsule) {
      // Radius 0.7 R and axis half-length h with pi r^2 2h + 4/3 pi r^3 = 4/3 pi R^3.
      const double r = 0.7 * R, h = (4.0 / 3.0) * (R * R * R - r * r * r) / (2 * r * r);
      Eigen::Vector3d axis = randomRotation(rng) * Eigen::Vector3d::UnitZ();
      Eigen::Vector3d a = s.center - h * axis, b = s.center + h * axis;
      out.list.push_back(std::make_shared<Capsule>(a, b, r));
      out.json.push_back({{"type", "capsule"}, {"a", vec(a)}, {"b", vec(b)}, {"radius", r}});
    } else {
      std::vector<Eigen::Vector3d> pts;
      surfacePoints(s, kPointsPerSphere, pts);
      addCloud(out, std::move(pts), R * std::sqrt(4 * M_PI / kPointsPerSphere), field);
    }
  }
  return out;
}

}  // namespace roadmap::bench
