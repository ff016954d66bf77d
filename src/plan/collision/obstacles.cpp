#include "roadmap/obstacles.h"

#include <algorithm>
#include <cmath>

namespace roadmap {

// Below this bending the arc is a straight segment to within L * phi / 8 < 2e-9 m.
constexpr double kStraightPhi = 1e-7;

double pointToSegmentDistance(const Eigen::Vector3d& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  Eigen::Vector3d ab = b - a;
  double len2 = ab.squaredNorm();
  double t = len2 > 0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - q).norm();
}

double pointToArcDistance(const Eigen::Vector3d& q, const Frame& base, const ArcParams& arc, double L) {
  Eigen::Vector3d local = base.R.transpose() * (q - base.p);
  double c = std::cos(arc.theta), s = std::sin(arc.theta);
  double u = c * local.x() + s * local.y();   // along the bending direction
  double h = -s * local.x() + c * local.y();  // normal to the bending plane
  double w = local.z();
  if (arc.phi < kStraightPhi) {
    double wc = std::clamp(w, 0.0, L);
    return std::sqrt(u * u + h * h + (w - wc) * (w - wc));
  }
  // In the bending plane the arc is (lambda (1 - cos a), lambda sin a), a in [0, phi],
  // a circle of radius lambda about (lambda, 0).
  double lambda = L / arc.phi;
  double du = u - lambda;
  double rho = std::hypot(du, w);
  double beta = std::atan2(w, -du);  // angle of q seen from the centre, same parametrisation as a
  double in_plane;
  if (rho == 0.0) {
    in_plane = lambda;
  } else if ((beta >= 0.0 && beta <= arc.phi) || beta <= arc.phi - 2.0 * M_PI) {  // phi may exceed pi slightly
    in_plane = std::abs(rho - lambda);
  } else {
    // Outside the arc's angular range the nearest point is an end point.
    double eu = lambda * (1.0 - std::cos(arc.phi)), ew = lambda * std::sin(arc.phi);
    double d0 = std::hypot(u, w), d1 = std::hypot(u - eu, w - ew);
    in_plane = std::min(d0, d1);
  }
  return std::sqrt(h * h + in_plane * in_plane);
}

double Sphere::distanceToArc(const Frame& base, const ArcParams& arc, double L) const {
  return pointToArcDistance(center_, base, arc, L) - radius_;
}

double Sphere::distanceToSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  return pointToSegmentDistance(center_, a, b) - radius_;
}

double Sphere::distanceAndGradient(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  Eigen::Vector3d v = p - center_;
  double n = v.norm();
  *gradient = n > 0 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::UnitZ();
  return n - radius_;
}

bool Sphere::coversBox(const Eigen::Vector3d& center, double half_edge, double margin) const {
  return (center - center_).norm() + std::sqrt(3.0) * half_edge < radius_ + margin;
}

bool sectionInCollision(const Obstacle& ob, const Frame& base, const ArcParams& arc, const Frame& end,
                        const RobotDescription& robot, double arm_radius) {
  // Cheap reject: the section lies within L of its base point.
  if (ob.fartherThan(base.p, robot.L + robot.sigma + arm_radius)) return false;
  if (ob.arcCloserThan(base, arc, robot.L, arm_radius)) return true;
  return robot.sigma > 0 && ob.distanceToSegment(end.p, end.p + robot.sigma * end.R.col(2)) < arm_radius;
}

bool inCollision(const ArmPose& pose, const RobotDescription& robot, const ObstacleList& obstacles,
                 double arm_radius) {
  for (const auto& ob : obstacles)
    for (int i = 0; i < kSections; ++i)
      if (sectionInCollision(*ob, pose.section_base[i], pose.arcs[i], pose.section_end[i], robot, arm_radius))
        return true;
  return false;
}

}  // namespace roadmap
