#include "roadmap/collision/obstacles.h"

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

ArcPointDistance::ArcPointDistance(const Frame& base, const ArcParams& arc, double L)
    : base_(base), phi_(arc.phi), L_(L), c_(std::cos(arc.theta)), s_(std::sin(arc.theta)) {
  if (phi_ >= kStraightPhi) {
    lambda_ = L / phi_;
    end_u_ = lambda_ * (1.0 - std::cos(phi_));
    end_w_ = lambda_ * std::sin(phi_);
  }
}

double ArcPointDistance::operator()(const Eigen::Vector3d& q) const {
  Eigen::Vector3d local = base_.R.transpose() * (q - base_.p);
  double u = c_ * local.x() + s_ * local.y();   // along the bending direction
  double h = -s_ * local.x() + c_ * local.y();  // normal to the bending plane
  double w = local.z();
  if (phi_ < kStraightPhi) {
    double wc = std::clamp(w, 0.0, L_);
    return std::sqrt(u * u + h * h + (w - wc) * (w - wc));
  }
  // In the bending plane the arc is (lambda (1 - cos a), lambda sin a), a in [0, phi],
  // a circle of radius lambda about (lambda, 0).
  double du = u - lambda_;
  double rho = std::hypot(du, w);
  double beta = std::atan2(w, -du);  // angle of q seen from the centre, same parametrisation as a
  double in_plane;
  if (rho == 0.0) {
    in_plane = lambda_;
  } else if ((beta >= 0.0 && beta <= phi_) || beta <= phi_ - 2.0 * M_PI) {  // phi may exceed pi slightly
    in_plane = std::abs(rho - lambda_);
  } else {
    // Outside the arc's angular range the nearest point is an end point.
    double d0 = std::hypot(u, w), d1 = std::hypot(u - end_u_, w - end_w_);
    in_plane = std::min(d0, d1);
  }
  return std::sqrt(h * h + in_plane * in_plane);
}

double pointToArcDistance(const Eigen::Vector3d& q, const Frame& base, const ArcParams& arc, double L) {
  return ArcPointDistance(base, arc, L)(q);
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

size_t obstacleBytes(const ObstacleList& obstacles) {
  size_t bytes = obstacles.capacity() * sizeof(obstacles[0]);
  for (const auto& ob : obstacles) bytes += ob->bytes();
  return bytes;
}

bool sectionInCollision(const Obstacle& ob, const Frame& base, const ArcParams& arc, const Frame& end,
                        const SectionGeometry& robot, double arm_radius) {
  // Cheap reject: the section lies within L of its base point.
  if (ob.fartherThan(base.p, robot.L + robot.sigma + arm_radius)) return false;
  if (ob.arcCloserThan(base, arc, robot.L, arm_radius)) return true;
  return robot.sigma > 0 && ob.distanceToSegment(end.p, end.p + robot.sigma * end.R.col(2)) < arm_radius;
}

bool inCollision(const ArmPose& pose, const RobotDescription& robot, const ObstacleList& obstacles, double arm_radius) {
  for (const auto& ob : obstacles)
    for (int i = 0; i < robot.sectionCount(); ++i)
      if (sectionInCollision(*ob, pose.section_base[i], pose.arcs[i], pose.section_end[i], robot.sections[i],
                             arm_radius))
        return true;
  return false;
}

}  // namespace roadmap
