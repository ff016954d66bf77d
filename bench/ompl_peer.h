// The peer a robotics user would reach for: OMPL's RRT-Connect plus its PathSimplifier over
// the six actuator variables. State validity: every section inside its ellipse and the actuator range, no
// obstacle within arm_radius; motion validity: the certified motion check (motion_check.h); goal: the tip in
// the goal cube, as goal states found by the IK baseline from the start and from random valid seeds. Built only
// with the bench (ROADMAP_WITH_OMPL). Not thread-safe: OMPL's random generator is global.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "roadmap/ik/ik_baseline.h"
#include "roadmap/store/reader.h"

namespace roadmap::bench {

struct PeerResult {
  bool success = false;
  std::string status;  // ok, no_goal_sample, not_solved, invalid_path (a bug if it ever shows)
  double time_ms = 0;  // goal sampling + planning + simplification
  double cost = 0;     // the metric's sum over the simplified path
  size_t waypoints = 0;
  size_t goal_samples = 0;
  double min_clearance = INFINITY;
  uint64_t motions_checked = 0;
};

// Call once per process before the first plan: OMPL seeds its generator once.
void seedOmplPeer(uint32_t seed);

PeerResult runOmplPeer(const Roadmap& rm, const ArmLengths& start, const Eigen::Vector3d& goal,
                       const ObstacleList& obstacles, double arm_radius, Metric metric, double deadline_ms);

}  // namespace roadmap::bench
