#include "roadmap/model/kinematics.h"

#include <cmath>

namespace roadmap {

ArcParams arcFromLengths(double l1, double l2, double r) {
  ArcParams arc;
  arc.theta = std::atan2(std::sqrt(3.0) * l2, 2.0 * l1 - l2);
  arc.phi = 2.0 * std::sqrt(l1 * l1 - l1 * l2 + l2 * l2) / (r * std::sqrt(3.0));
  return arc;
}

// Below this |x| the series is exact to double precision (first dropped term < 1e-22 relative).
constexpr double kSeriesBranch = 1e-3;

double versineOverX(double x) {
  if (std::abs(x) < kSeriesBranch) {
    double x2 = x * x;
    return x * (0.5 - x2 * (1.0 / 24.0 - x2 / 720.0));
  }
  double s = std::sin(0.5 * x);
  return 2.0 * s * s / x;
}

double sincX(double x) {
  if (std::abs(x) < kSeriesBranch) {
    double x2 = x * x;
    return 1.0 - x2 * (1.0 / 6.0 - x2 * (1.0 / 120.0 - x2 / 5040.0));
  }
  return std::sin(x) / x;
}

Eigen::Vector3d sectionPoint(const ArcParams& arc, double L, double xi) {
  double a = xi * arc.phi;
  double radial = L * xi * versineOverX(a);
  return {radial * std::cos(arc.theta), radial * std::sin(arc.theta), L * xi * sincX(a)};
}

Frame sectionTransform(const ArcParams& arc, const SectionGeometry& robot, double xi, bool with_joint) {
  double a = xi * arc.phi;
  double c = std::cos(arc.theta), s = std::sin(arc.theta);
  double ca = std::cos(a), sa = std::sin(a);
  double half = std::sin(0.5 * a);
  double cam1 = -2.0 * half * half;  // cos(a) - 1 without cancellation
  Frame f;
  f.R << 1.0 + c * c * cam1, c * s * cam1, c * sa, c * s * cam1, 1.0 + s * s * cam1, s * sa, -c * sa, -s * sa, ca;
  f.p = sectionPoint(arc, robot.L, xi);
  if (with_joint) {
    f.p += robot.sigma * f.R.col(2);
    if (robot.gamma != 0.0) {
      double cg = std::cos(robot.gamma), sg = std::sin(robot.gamma);
      Eigen::Matrix3d rz;
      rz << cg, -sg, 0, sg, cg, 0, 0, 0, 1;
      f.R = (f.R * rz).eval();
    }
  }
  return f;
}

ArmPose forwardKinematics(const ArmLengths& lengths, const RobotDescription& robot) {
  ArmPose pose;
  Frame base;  // world
  const int n = robot.sectionCount();
  pose.arcs = PerSection<ArcParams>(n);
  pose.section_base = pose.section_end = PerSection<Frame>(n);
  for (int i = 0; i < n; ++i) {
    const SectionGeometry& section = robot.sections[i];
    pose.arcs[i] = arcFromLengths(lengths[i][0], lengths[i][1], section.r);
    pose.section_base[i] = base;
    pose.section_end[i] = composeFrames(base, sectionTransform(pose.arcs[i], section, 1.0, false));
    Frame joint = sectionTransform(pose.arcs[i], section, 1.0, true);
    base = i == 0 ? joint : composeFrames(base, joint);  // same operations as the builder's
  }
  pose.tip = base.p;
  return pose;
}

std::vector<Eigen::Vector3d> backbonePoints(const ArmPose& pose, const RobotDescription& robot, int per_section) {
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(1 + robot.sectionCount() * per_section);
  pts.push_back(Eigen::Vector3d::Zero());
  for (int i = 0; i < robot.sectionCount(); ++i)
    for (int k = 1; k <= per_section; ++k)
      pts.push_back(applyFrame(pose.section_base[i],
                               sectionPoint(pose.arcs[i], robot.sections[i].L, static_cast<double>(k) / per_section)));
  return pts;
}

}  // namespace roadmap
