// Obstacles and exact arm-obstacle distances (SPEC 4.2). Immutable; thread-safe.
#pragma once

#include <memory>
#include <vector>

#include "roadmap/kinematics.h"

namespace roadmap {

// One kind of obstacle. New kinds (boxes, capsules) implement these three.
class Obstacle {
 public:
  virtual ~Obstacle() = default;
  // Distance from the obstacle's surface to the section arc `arc` (length L) expressed in
  // frame `base`; <= 0 when they touch or overlap.
  virtual double distanceToArc(const Frame& base, const ArcParams& arc, double L) const = 0;
  virtual double distanceToSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const = 0;
  virtual double distanceToPoint(const Eigen::Vector3d& p) const = 0;
  // True when every point of the axis-aligned box lies closer than `margin` to the obstacle.
  virtual bool coversBox(const Eigen::Vector3d& center, double half_edge, double margin) const = 0;
};

class Sphere final : public Obstacle {
 public:
  Sphere(const Eigen::Vector3d& center, double radius) : center_(center), radius_(radius) {}
  double distanceToArc(const Frame& base, const ArcParams& arc, double L) const override;
  double distanceToSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const override;
  double distanceToPoint(const Eigen::Vector3d& p) const override { return (p - center_).norm() - radius_; }
  bool coversBox(const Eigen::Vector3d& center, double half_edge, double margin) const override;
  const Eigen::Vector3d& center() const { return center_; }
  double radius() const { return radius_; }

 private:
  Eigen::Vector3d center_;
  double radius_;
};

using ObstacleList = std::vector<std::shared_ptr<const Obstacle>>;

// Exact distance from point q to a constant-curvature arc of length L in frame `base`.
double pointToArcDistance(const Eigen::Vector3d& q, const Frame& base, const ArcParams& arc, double L);
double pointToSegmentDistance(const Eigen::Vector3d& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// True when the arm in `pose` comes closer than arm_radius to any obstacle: each
// section's arc, and the straight joint segment of length sigma after it.
bool inCollision(const ArmPose& pose, const RobotDescription& robot, const ObstacleList& obstacles,
                 double arm_radius);

}  // namespace roadmap
