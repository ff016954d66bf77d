// Obstacles and exact arm-obstacle distances (docs/spec.md 4.2). Immutable; thread-safe.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "roadmap/model/kinematics.h"

namespace roadmap {

// Arc distances of the kinds that bound them by branch and bound (box, capsule) are certified
// lower bounds within this of the exact distance (docs/obstacles.md).
constexpr double kArcDistanceTolerance = 1e-6;

// One kind of obstacle: everything the planners, the collision check, the motion check and the
// IK and refinement penalties know of it. A new kind implements the pure methods and adds a row
// to the request parser's table (src/api/obstacle_json.cpp); nothing else changes. Distances are
// signed (negative inside), in metres; implementations must be exact or err on the near side
// (never report more clearance than there is). Kinds: Sphere here; Box, Capsule, PointCloud in
// roadmap/collision/obstacle_shapes.h. Immutable; thread-safe.
// How sharp a lower bound of a distance must be: within max(absolute, min(largest, relative x (d - floor)))
// of the distance d, and no sharper than `cap` (a distance at or beyond it may be reported as any value from
// cap to d). A certificate needs only lower bounds, and near the contact threshold `floor` sharp ones; far
// from it a coarse one serves and costs a point cloud far fewer searches; a penalty that vanishes beyond a
// margin needs nothing beyond it. {0, 0}: exact below cap.
struct DistancePrecision {
  double absolute = 0;  // metres
  double relative = 0;  // of the margin above floor
  double floor = 0;     // metres, in the obstacle's distance (the arm radius for a motion check)
  double largest = std::numeric_limits<double>::infinity();  // metres
  double cap = std::numeric_limits<double>::infinity();      // metres, in the obstacle's distance
};

// A point cloud's point nearest an arc, as a ball: what the cloud is, to first order, for arcs near that one.
struct NearestBall {
  bool within = false;  // some point lies closer than the cap asked for; else no ball
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0;
};

class Obstacle {
 public:
  virtual ~Obstacle() = default;
  // Distance from the obstacle to the section arc `arc` (backbone length L) expressed in
  // frame `base`: a lower bound d' with d - kArcDistanceTolerance <= d' <= d when apart,
  // <= 0 when they touch or overlap.
  virtual double distanceToArc(const Frame& base, const ArcParams& arc, double L) const = 0;
  // Conservative decision: true whenever the arc comes closer than `threshold` (it may also be
  // true within kArcDistanceTolerance above it). The default compares distanceToArc.
  virtual bool arcCloserThan(const Frame& base, const ArcParams& arc, double L, double threshold) const {
    return distanceToArc(base, arc, L) < threshold;
  }
  // Distance from the obstacle to the straight segment a-b (a joint between sections).
  virtual double distanceToSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const = 0;
  // Lower bounds of the two distances above within `precision` of them (never above distanceToArc,
  // distanceToSegment). The defaults are the distances themselves.
  virtual double arcDistanceLowerBound(const Frame& base, const ArcParams& arc, double L,
                                       const DistancePrecision& /*precision*/) const {
    return distanceToArc(base, arc, L);
  }
  virtual double segmentDistanceLowerBound(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                           const DistancePrecision& /*precision*/) const {
    return distanceToSegment(a, b);
  }
  // Cheap reject: true only when the obstacle is at least `distance` from p (false is always
  // safe). The default compares distanceToPoint.
  virtual bool fartherThan(const Eigen::Vector3d& p, double distance) const { return distanceToPoint(p) >= distance; }
  // Distance from the obstacle to the point p.
  virtual double distanceToPoint(const Eigen::Vector3d& p) const = 0;
  // The same with its gradient in p (unit length where defined; any unit vector where it is not),
  // for penalty terms of optimizers (IK, refinement).
  virtual double distanceAndGradient(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const = 0;
  // True only when every point of the axis-aligned cube (centre, half edge) lies closer than
  // `margin` to the obstacle, so no configuration with its tip there can be free; false is
  // always safe (the cube is then examined configuration by configuration).
  virtual bool coversBox(const Eigen::Vector3d& center, double half_edge, double margin) const = 0;
  // For a penalty's finite differences near one arc: the point of a point cloud nearest the arc when it
  // lies within `cap` of it (distances as distanceToArc), else a ball that is not `within`; nothing for
  // the other kinds (each is its own stand-in).
  virtual std::optional<NearestBall> nearestBallToArc(const Frame& /*base*/, const ArcParams& /*arc*/, double /*L*/,
                                                      double /*cap*/) const {
    return std::nullopt;
  }
  // Whether arcCloserThan costs far less than distanceToArc (a point cloud's verdict stops at the first
  // point within reach; its distance searches to the nearest): a motion check then asks the verdict first.
  virtual bool verdictCheaperThanDistance() const { return false; }
  // Memory held by the obstacle, bytes (its acceleration structures included), for stores that
  // keep prepared obstacle sets under a byte budget.
  virtual size_t bytes() const = 0;
};

class Sphere final : public Obstacle {
 public:
  Sphere(const Eigen::Vector3d& center, double radius) : center_(center), radius_(radius) {}
  double distanceToArc(const Frame& base, const ArcParams& arc, double L) const override;
  double distanceToSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const override;
  double distanceToPoint(const Eigen::Vector3d& p) const override { return (p - center_).norm() - radius_; }
  double distanceAndGradient(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const override;
  bool coversBox(const Eigen::Vector3d& center, double half_edge, double margin) const override;
  size_t bytes() const override { return sizeof(*this); }
  const Eigen::Vector3d& center() const { return center_; }
  double radius() const { return radius_; }

 private:
  Eigen::Vector3d center_;
  double radius_;
};

// A prepared obstacle set: built once, then shared read-only by any number of queries.
using ObstacleList = std::vector<std::shared_ptr<const Obstacle>>;
size_t obstacleBytes(const ObstacleList& obstacles);

// Exact distance from point q to a constant-curvature arc of length L in frame `base`.
double pointToArcDistance(const Eigen::Vector3d& q, const Frame& base, const ArcParams& arc, double L);
// The same for many points of one arc: the arc's trigonometry once (the same values, bit for bit).
// Holds a reference to `base`.
class ArcPointDistance {
 public:
  ArcPointDistance(const Frame& base, const ArcParams& arc, double L);
  double operator()(const Eigen::Vector3d& q) const;

 private:
  const Frame& base_;
  double phi_, L_, c_, s_;
  double lambda_ = 0, end_u_ = 0, end_w_ = 0;  // bending radius and the end point in the bending plane
};
double pointToSegmentDistance(const Eigen::Vector3d& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// True when section `arc` (base frame `base`, end frame `end` without the joint) or the straight
// joint segment of length sigma after it comes closer than arm_radius to `ob`. The one test that
// inCollision and the planner's per-query purge (collision_purge.h) share, so their verdicts agree.
bool sectionInCollision(const Obstacle& ob, const Frame& base, const ArcParams& arc, const Frame& end,
                        const SectionGeometry& section, double arm_radius);

// True when the arm in `pose` comes closer than arm_radius to any obstacle: each
// section's arc, and the straight joint segment of length sigma after it.
bool inCollision(const ArmPose& pose, const RobotDescription& robot, const ObstacleList& obstacles, double arm_radius);

}  // namespace roadmap
