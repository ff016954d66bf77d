// An independent reference of docs/spec.md 1 and 2 for arms of any number of sections: each section's
// transform as the product of 4x4 elementary transforms (long double), the chain of eq. 6, the valid grid
// samples of each section and mixed-radix ids. Only the robot's and discretization's fields are read; no
// product function is called.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "roadmap/model/cube.h"
#include "roadmap/model/robot.h"

namespace roadmap::testing::reference {

using Mat4 = Eigen::Matrix<long double, 4, 4>;
using Vec3 = Eigen::Matrix<long double, 3, 1>;

inline Mat4 rz(long double a) {
  Mat4 m = Mat4::Identity();
  m(0, 0) = std::cos(a), m(0, 1) = -std::sin(a);
  m(1, 0) = std::sin(a), m(1, 1) = std::cos(a);
  return m;
}
inline Mat4 ry(long double a) {
  Mat4 m = Mat4::Identity();
  m(0, 0) = std::cos(a), m(0, 2) = std::sin(a);
  m(2, 0) = -std::sin(a), m(2, 2) = std::cos(a);
  return m;
}
inline Mat4 translate(long double x, long double y, long double z) {
  Mat4 m = Mat4::Identity();
  m(0, 3) = x, m(1, 3) = y, m(2, 3) = z;
  return m;
}

// Paper eq. 3 as docs/spec.md 1 writes it.
struct Arc {
  long double theta, phi;
};
inline Arc arc(long double l1, long double l2, long double r) {
  return {std::atan2(std::sqrt(3.0L) * l2, 2 * l1 - l2),
          2 * std::sqrt(l1 * l1 - l1 * l2 + l2 * l2) / (r * std::sqrt(3.0L))};
}

// T_i(xi) = Rz(theta) Px(lambda) Ry(xi phi) Px(-lambda) Rz(-theta), then at the section's end (with_joint)
// Pz(sigma) Rz(gamma); lambda = L / phi, a straight segment of length xi L when phi = 0.
inline Mat4 sectionTransform(long double l1, long double l2, const SectionGeometry& g, long double xi,
                             bool with_joint) {
  const Arc a = arc(l1, l2, g.r);
  Mat4 t;
  if (a.phi == 0) {
    t = translate(0, 0, xi * g.L);
  } else {
    const long double lambda = g.L / a.phi;
    t = rz(a.theta) * translate(lambda, 0, 0) * ry(xi * a.phi) * translate(-lambda, 0, 0) * rz(-a.theta);
  }
  if (with_joint) t = t * translate(0, 0, g.sigma) * rz(g.gamma);
  return t;
}

using Lengths = std::vector<std::array<double, 2>>;  // (l1, l2) per section, from the base

// The chain of eq. 6: base[i] is section i's base frame (world for section 1), end[i] = base[i] T_i(1)
// without the joint; the tip is the origin of the frame after the last section's joint.
struct Chain {
  std::vector<Mat4> base, end;
  Mat4 tipFrame = Mat4::Identity();
  Vec3 tip() const { return tipFrame.block<3, 1>(0, 3); }
};
inline Chain chain(const Lengths& l, const RobotDescription& robot) {
  Chain c;
  for (size_t i = 0; i < l.size(); ++i) {
    const SectionGeometry& g = robot.sections[static_cast<int>(i)];
    c.base.push_back(c.tipFrame);
    c.end.push_back(c.tipFrame * sectionTransform(l[i][0], l[i][1], g, 1, false));
    c.tipFrame = c.tipFrame * sectionTransform(l[i][0], l[i][1], g, 1, true);
  }
  return c;
}
// The world points of section i's backbone: the origin carried through the same elementary transforms,
// (base Rz(theta)) (Px(lambda) (Ry(xi phi) (Px(-lambda) Rz(-theta) origin))), so that lambda cancels in one
// subtraction however small phi is; only Ry changes with xi.
class BackbonePoints {
 public:
  BackbonePoints(const Chain& c, const Lengths& l, const RobotDescription& robot, int i)
      : arc_(arc(l[i][0], l[i][1], robot.sections[i].r)), L_(robot.sections[i].L) {
    if (arc_.phi == 0) {
      left_ = c.base[i];
      return;
    }
    lambda_ = L_ / arc_.phi;
    left_ = c.base[i] * rz(arc_.theta);
    right_ = translate(-lambda_, 0, 0) * (rz(-arc_.theta) * right_);
  }
  Vec3 operator()(long double xi) const {
    if (arc_.phi == 0) return (left_ * (translate(0, 0, xi * L_) * right_)).head<3>();
    return (left_ * (translate(lambda_, 0, 0) * (ry(xi * arc_.phi) * right_))).head<3>();
  }

 private:
  Arc arc_;
  long double L_, lambda_ = 0;
  Mat4 left_;
  Eigen::Matrix<long double, 4, 1> right_{0, 0, 0, 1};
};
inline Vec3 backbonePoint(const Chain& c, const Lengths& l, const RobotDescription& robot, int i, long double xi) {
  return BackbonePoints(c, l, robot, i)(xi);
}

// Whether `key` is the cube of p (docs/spec.md 3), either cube when p lies within `tol` of a face: the tips of
// straight or planar sections lie on faces, where a last bit decides.
inline bool inCubeOf(const Vec3& p, const CubeKey& key, double d, double tol = 1e-9) {
  const int k[3] = {key.x, key.y, key.z};
  for (int a = 0; a < 3; ++a) {
    const double t = static_cast<double>(p[a]);
    if (k[a] < std::floor((t - tol) / d) || k[a] > std::floor((t + tol) / d)) return false;
  }
  return true;
}

// docs/spec.md 2: the grid (j1, j2) in row-major order, kept where the section's g(l1, l2) >= 0.
struct GridSample {
  int j1, j2;
  double l1, l2;
};
inline std::vector<GridSample> validSamples(const SectionGeometry& g, const SectionSampling& s) {
  std::vector<GridSample> out;
  const int n = s.samples_per_actuator;
  const Ellipse& e = g.ellipse;
  for (int j1 = 0; j1 < n; ++j1)
    for (int j2 = 0; j2 < n; ++j2) {
      const double l1 = s.length_min + (s.length_max - s.length_min) * j1 / (n - 1);
      const double l2 = s.length_min + (s.length_max - s.length_min) * j2 / (n - 1);
      if (e.a * l1 * l1 + e.b * l1 * l2 + e.c * l2 * l2 + e.d * l1 + e.e * l2 + e.f >= 0)
        out.push_back({j1, j2, l1, l2});
    }
  return out;
}

// Every section's valid samples, and ids as mixed-radix numbers over their counts, section 1 most significant.
struct Grid {
  std::vector<std::vector<GridSample>> sections;
  Grid(const RobotDescription& robot, const Discretization& disc) {
    for (int i = 0; i < robot.sectionCount(); ++i)
      sections.push_back(validSamples(robot.sections[i], disc.sections[i]));
  }
  uint64_t count() const {
    uint64_t n = 1;
    for (const auto& s : sections) n *= s.size();
    return n;
  }
  std::vector<int> digits(uint64_t id) const {
    std::vector<int> d(sections.size());
    for (size_t i = sections.size(); i-- > 0;) {
      d[i] = static_cast<int>(id % sections[i].size());
      id /= sections[i].size();
    }
    return d;
  }
  uint64_t number(const std::vector<int>& d) const {
    uint64_t id = 0, weight = 1;
    for (size_t i = sections.size(); i-- > 0;) {
      id += weight * static_cast<uint64_t>(d[i]);
      weight *= sections[i].size();
    }
    return id;
  }
  Lengths lengths(uint64_t id) const {
    Lengths l;
    const std::vector<int> d = digits(id);
    for (size_t i = 0; i < d.size(); ++i) l.push_back({sections[i][d[i]].l1, sections[i][d[i]].l2});
    return l;
  }
};

// The tips of every configuration of the grid, by id: each section's transforms once, then the chain.
inline std::vector<Vec3> allTips(const Grid& grid, const RobotDescription& robot) {
  std::vector<std::vector<Mat4>> t(grid.sections.size());
  for (size_t i = 0; i < t.size(); ++i)
    for (const GridSample& s : grid.sections[i])
      t[i].push_back(sectionTransform(s.l1, s.l2, robot.sections[static_cast<int>(i)], 1, true));
  std::vector<Vec3> tips(grid.count());
  for (uint64_t id = 0; id < tips.size(); ++id) {
    const std::vector<int> d = grid.digits(id);
    Mat4 m = t[0][d[0]];
    for (size_t i = 1; i < d.size(); ++i) m = m * t[i][d[i]];
    tips[id] = m.block<3, 1>(0, 3);
  }
  return tips;
}

}  // namespace roadmap::testing::reference
