#include "camera_scene.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Geometry>

#include "cases.h"

namespace roadmap::bench {

namespace {

constexpr double kNoHit = std::numeric_limits<double>::infinity();
constexpr int kWidth = 640, kHeight = 480;
constexpr double kFocal = 525.0;       // pixels (a Kinect-like 62 degree horizontal field of view)
constexpr double kTableTop = -0.12;    // metres; the arm's base is at the origin, pointing up
constexpr double kDepthNoise = 0.001;  // standard deviation along the ray, metres

// Ray o + t d (d unit) against an axis-aligned box: the entry distance, or kNoHit.
double hitBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
              const Eigen::Vector3d& hi) {
  double t0 = 0, t1 = kNoHit;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < lo[a] || o[a] > hi[a]) return kNoHit;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return kNoHit;
  }
  return t0 > 0 ? t0 : kNoHit;
}

double hitSphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d m = o - c;
  const double b = m.dot(d), disc = b * b - (m.squaredNorm() - r * r);
  if (disc < 0) return kNoHit;
  const double t = -b - std::sqrt(disc);
  return t > 0 ? t : kNoHit;
}

// A vertical cylinder (axis along z through (cx, cy), z in [z0, z1]) with its top cap.
double hitCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double cx, double cy, double r, double z0,
                   double z1) {
  double best = kNoHit;
  const double ox = o.x() - cx, oy = o.y() - cy;
  const double a = d.x() * d.x() + d.y() * d.y(), b = ox * d.x() + oy * d.y(), c = ox * ox + oy * oy - r * r;
  if (a > 1e-15) {
    const double disc = b * b - a * c;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / a, z = o.z() + t * d.z();
      if (t > 0 && z >= z0 && z <= z1) best = t;
    }
  }
  if (std::abs(d.z()) > 1e-15) {
    const double t = (z1 - o.z()) / d.z();
    const double x = ox + t * d.x(), y = oy + t * d.y();
    if (t > 0 && x * x + y * y <= r * r) best = std::min(best, t);
  }
  return best;
}

struct Scene {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> boxes;  // lo, hi (the table is the first)
  struct Cylinder {
    double x, y, r, z0, z1;
  };
  std::vector<Cylinder> cylinders;
  std::vector<std::pair<Eigen::Vector3d, double>> spheres;

  double hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    double t = kNoHit;
    for (const auto& [lo, hi] : boxes) t = std::min(t, hitBox(o, d, lo, hi));
    for (const Cylinder& c : cylinders) t = std::min(t, hitCylinder(o, d, c.x, c.y, c.r, c.z0, c.z1));
    for (const auto& [c, r] : spheres) t = std::min(t, hitSphere(o, d, c, r));
    return t;
  }
};

// A spot on the table within the arm's reach: 0.15-0.35 m from the base's axis.
Eigen::Vector2d spotInReach(SplitMix64& rng) {
  const double a = 2 * M_PI * rng.unit(), rho = 0.15 + 0.2 * rng.unit();
  return {rho * std::cos(a), rho * std::sin(a)};
}

Scene drawScene(SplitMix64& rng, std::string& description) {
  Scene s;
  s.boxes.push_back({Eigen::Vector3d(-0.8, -0.6, kTableTop - 0.03), Eigen::Vector3d(0.8, 0.6, kTableTop)});
  char line[160];
  description = "table top z=-0.12 (1.6 x 1.2 m)";
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector2d at = spotInReach(rng);
    const Eigen::Vector3d half(0.03 + 0.03 * rng.unit(), 0.03 + 0.03 * rng.unit(), 0.03 + 0.05 * rng.unit());
    s.boxes.push_back({Eigen::Vector3d(at.x() - half.x(), at.y() - half.y(), kTableTop),
                       Eigen::Vector3d(at.x() + half.x(), at.y() + half.y(), kTableTop + 2 * half.z())});
    std::snprintf(line, sizeof line, "; box at (%.2f, %.2f) %.0fx%.0fx%.0f cm", at.x(), at.y(), 200 * half.x(),
                  200 * half.y(), 200 * half.z());
    description += line;
  }
  const Eigen::Vector2d c = spotInReach(rng);
  const double r = 0.03 + 0.02 * rng.unit(), h = 0.1 + 0.1 * rng.unit();
  s.cylinders.push_back({c.x(), c.y(), r, kTableTop, kTableTop + h});
  std::snprintf(line, sizeof line, "; cylinder at (%.2f, %.2f) r %.0f cm h %.0f cm", c.x(), c.y(), 100 * r, 100 * h);
  description += line;
  const Eigen::Vector2d b = spotInReach(rng);
  const double R = 0.04 + 0.03 * rng.unit();
  s.spheres.push_back({Eigen::Vector3d(b.x(), b.y(), kTableTop + R), R});
  std::snprintf(line, sizeof line, "; sphere at (%.2f, %.2f) r %.0f cm", b.x(), b.y(), 100 * R);
  description += line;
  return s;
}

// A standard normal draw (Box-Muller over the bench's own generator).
double normal(SplitMix64& rng) {
  const double u1 = std::max(rng.unit(), 1e-300), u2 = rng.unit();
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
}

}  // namespace

CameraScene cameraScene(uint64_t seed, size_t max_points) {
  SplitMix64 rng(seed * 0xD6E8FEB86659FD93ull + 0x5CA1AB1Eull);
  CameraScene out;
  const Scene scene = drawScene(rng, out.description);
  // Above and beside the arm, looking down at the table under it.
  const Eigen::Vector3d eye(0.75, -0.55, 0.65), target(0.0, 0.0, kTableTop);
  const Eigen::Vector3d forward = (target - eye).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized(), down = forward.cross(right);
  std::vector<Eigen::Vector3d> hits;
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < kWidth; ++u) {
      const Eigen::Vector3d d =
          (forward + ((u + 0.5 - kWidth / 2.0) / kFocal) * right + ((v + 0.5 - kHeight / 2.0) / kFocal) * down)
              .normalized();
      const double t = scene.hit(eye, d);
      if (t == kNoHit) continue;
      hits.push_back(eye + (t + kDepthNoise * normal(rng)) * d);
    }
  out.hits = hits.size();
  if (max_points == 0 || hits.size() <= max_points) {
    out.points = std::move(hits);
  } else {
    // Evenly over the image (rows, then columns), so the density stays the camera's.
    for (size_t k = 0; k < max_points; ++k) out.points.push_back(hits[k * hits.size() / max_points]);
  }
  // The table's far edge is about 1.9 m away, seen at a grazing angle: rays there land ~1 cm apart.
  out.point_radius = 0.005;
  return out;
}

}  // namespace roadmap::bench
