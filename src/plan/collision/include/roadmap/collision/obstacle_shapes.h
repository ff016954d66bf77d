// Obstacle kinds beyond the sphere: box, capsule, point cloud. Distances, tolerances
// and their derivations: docs/obstacles.md. Immutable after construction; thread-safe.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "roadmap/collision/distance_field.h"
#include "roadmap/collision/obstacles.h"

namespace roadmap {

// A box: centre, half extents (each > 0) and a rotation (box frame to world).
class Box final : public Obstacle {
 public:
  Box(const Eigen::Vector3d& center, const Eigen::Vector3d& half_extents,
      const Eigen::Quaterniond& rotation = Eigen::Quaterniond::Identity());
  double distanceToArc(const Frame& base, const ArcParams& arc, double L) const override;
  bool arcCloserThan(const Frame& base, const ArcParams& arc, double L, double threshold) const override;
  double distanceToSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const override;
  double distanceToPoint(const Eigen::Vector3d& p) const override;
  double distanceAndGradient(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const override;
  bool coversBox(const Eigen::Vector3d& center, double half_edge, double margin) const override;
  size_t bytes() const override { return sizeof(*this); }

  // Used by the arc search: <= the smallest signed distance over segment a-b (exact when apart).
  double segmentLowerBound(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  const Eigen::Vector3d& center() const { return center_; }
  const Eigen::Vector3d& halfExtents() const { return half_; }
  const Eigen::Matrix3d& rotation() const { return R_; }

 private:
  Eigen::Vector3d toLocal(const Eigen::Vector3d& p) const { return R_.transpose() * (p - center_); }
  double localOutsideDistance(const Eigen::Vector3d& q) const;

  Eigen::Vector3d center_, half_;
  Eigen::Matrix3d R_;
};

// All points within `radius` of the segment a-b; a = b is a sphere.
class Capsule final : public Obstacle {
 public:
  Capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) : a_(a), b_(b), radius_(radius) {}
  double distanceToArc(const Frame& base, const ArcParams& arc, double L) const override;
  bool arcCloserThan(const Frame& base, const ArcParams& arc, double L, double threshold) const override;
  double distanceToSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const override;
  double distanceToPoint(const Eigen::Vector3d& p) const override;
  double distanceAndGradient(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const override;
  bool coversBox(const Eigen::Vector3d& center, double half_edge, double margin) const override;
  size_t bytes() const override { return sizeof(*this); }

  double segmentLowerBound(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const { return distanceToSegment(a, b); }
  const Eigen::Vector3d& a() const { return a_; }
  const Eigen::Vector3d& b() const { return b_; }
  double radius() const { return radius_; }

 private:
  Eigen::Vector3d a_, b_;
  double radius_;
};

// The union of balls of one radius around many points, with a k-d tree built once at
// construction (O(n log n)) and, when asked, a distance field (roadmap/collision/distance_field.h) that
// decides most queries without the tree. Every answer is the same with or without the field:
// arc and segment distances are exact (candidate points come from the tree via bounding balls of
// sub-arcs, each measured with the exact point-to-arc distance); the field only leaves out
// sub-arcs it proves far (docs/obstacles.md). An empty cloud is nowhere: every distance is
// +infinity. Immutable after construction; thread-safe to read, so one cloud may serve many
// queries at once.
class PointCloud final : public Obstacle {
 public:
  PointCloud(std::vector<Eigen::Vector3d> points, double radius);
  PointCloud(std::vector<Eigen::Vector3d> points, double radius, const DistanceFieldOptions& field);
  ~PointCloud() override;
  double distanceToArc(const Frame& base, const ArcParams& arc, double L) const override;
  bool arcCloserThan(const Frame& base, const ArcParams& arc, double L, double threshold) const override;
  double distanceToSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const override;
  bool fartherThan(const Eigen::Vector3d& p, double distance) const override;
  double distanceToPoint(const Eigen::Vector3d& p) const override;
  double distanceAndGradient(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const override;
  bool coversBox(const Eigen::Vector3d& center, double half_edge, double margin) const override;
  double arcDistanceLowerBound(const Frame& base, const ArcParams& arc, double L,
                               const DistancePrecision& precision) const override;
  double segmentDistanceLowerBound(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   const DistancePrecision& precision) const override;
  std::optional<NearestBall> nearestBallToArc(const Frame& base, const ArcParams& arc, double L,
                                              double cap) const override;
  bool verdictCheaperThanDistance() const override { return true; }
  size_t bytes() const override;

  const std::vector<Eigen::Vector3d>& points() const { return points_; }
  // Whether some point centre lies closer than `reach` to p (first hit ends the search).
  bool anyPointWithin(const Eigen::Vector3d& p, double reach) const;
  double radius() const { return radius_; }
  const DistanceField* field() const { return field_.get(); }
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }  // of the point centres
  // A certified lower bound of the distance from p to the nearest point centre, from the field
  // and the cloud's bounding box (0 inside the box where there is no field).
  double centreLowerBound(const Eigen::Vector3d& p) const;

  class Index;  // the k-d tree (nanoflann), private to obstacle_points.cpp

 private:
  // Nearest cloud point to p (index), with its distance; precondition: the cloud is not empty.
  size_t nearest(const Eigen::Vector3d& p, double* distance) const;
  bool coversBoxAt(const Eigen::Vector3d& center, double half_edge, double reach, int depth) const;

  std::vector<Eigen::Vector3d> points_;
  double radius_;
  Eigen::AlignedBox3d bounds_;  // the point centres' bounding box
  std::unique_ptr<Index> index_;
  size_t index_bytes_ = 0;
  std::unique_ptr<const DistanceField> field_;
};

// Distance between segments p0-p1 and q0-q1 (either may be a point).
double segmentToSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                                const Eigen::Vector3d& q1);

}  // namespace roadmap
