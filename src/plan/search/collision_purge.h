// The planner's per-query collision purge (docs/spec.md 4.2): the verdict of inCollision for roadmap
// configurations, section by section with per-query caches.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "roadmap/collision/obstacles.h"
#include "roadmap/model/discretization.h"

namespace roadmap {

// collides(id) == inCollision(samples.pose(ordinals(id)), robot, obstacles, arm_radius) for every id,
// bit for bit: the arm collides iff some (obstacle, section) pair does (sectionInCollision), and each
// pair's test depends only on the section's frames. Section 1's frames depend on s1 alone, section 2's
// on (s1, s2): unless it is the tip section, their verdicts are cached per query, filled lazily. The tip
// section is tested only against the obstacles that can reach it from the configuration's tip cube
// (nearCube); sections between the second and the tip section against every obstacle.
// Thread-safe: concurrent fills of one cache entry store the same value (relaxed atomics).
class CollisionPurge {
 public:
  // References must outlive the object.
  CollisionPurge(const SampleSet& samples, const RobotDescription& robot, const ObstacleList& obstacles,
                 double arm_radius);

  // The obstacles that may touch the tip section (arc or joint) of a configuration whose tip lies in the cube
  // (centre, half edge): all others are farther than the arm reaches back from its tip.
  std::vector<const Obstacle*> nearCube(const Eigen::Vector3d& center, double half_edge) const;

  // hit[k] = whether ids[k] collides. Precondition: every tip lies in the cube `near` was made for.
  // Ids in increasing order share the prefix of every section but the tip's in runs; each run composes
  // its frames once.
  void verdicts(const uint32_t* ids, size_t count, const std::vector<const Obstacle*>& near, char* hit) const;

 private:
  // A ball holding a sample's arc and the joint after it, in the section's base frame.
  struct Bound {
    Eigen::Vector3d center;
    double radius;
  };
  // Whether sample s of `section`, placed at `base`, or the joint after it touches one of `obstacles`;
  // `world`: base is the world frame (section 1).
  bool sectionCollides(int section, const Frame& base, int s, const std::vector<const Obstacle*>& obstacles,
                       bool world = false) const;
  bool firstCollides(int s1) const;
  bool secondCollides(int s1, int s2) const;

  const SampleSet& samples_;
  const RobotDescription& robot_;
  std::vector<const Obstacle*> obstacles_;
  double arm_radius_;
  PerSection<std::vector<Bound>> bounds_;  // per section, per sample
  // 0 unknown, 1 clear, 2 collides; first_ per s1, second_ per s1 * n2 + s2 (arms of 3 sections or more).
  std::unique_ptr<std::atomic<uint8_t>[]> first_, second_;
};

}  // namespace roadmap
