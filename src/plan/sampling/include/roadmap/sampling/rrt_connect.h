// A certified sampling planner (RRT-Connect, Kuffner and LaValle 2000) over the actuator space with the
// roadmap's configurations as samples: a fast first path where the direct motion is blocked and the layered
// search would refuse many motions before its first (docs/obstacles.md, "The sampling stage"). Every motion
// it keeps is certified by the ValidityChecker; it counts work, not time, so its answer is the same on every
// machine and at every thread count. Thread-safe: it reads the planner and the checker only.
#pragma once

#include <cstdint>

#include "roadmap/motion/validity.h"
#include "roadmap/search/planner.h"

namespace roadmap {

struct SamplingOptions {
  // Steps tried (extensions and connections, a configuration refused before its motion included) and
  // shortcut motions checked before it gives up (status Failed).
  uint64_t max_checks = 400;
  // The longest extension, as a fraction of each actuator's range (the largest over the actuators).
  double range = 0.25;
  // Free configurations of the goal cube the goal tree starts from: the nearest to the start by weight.
  int goal_roots = 8;
  // The share of samples drawn around the straight motion from the start to the nearest goal root (within
  // segment_spread of each actuator's range of it) instead of among all the roadmap's configurations: paths
  // that keep near the shortest one, cheaper to refine.
  double segment_bias = 0.5;
  double segment_spread = 0.15;
};

// From the query's start configuration (q.start_id, required) to a free configuration of the goal cube that the
// goal direction, if any, accepts. Status Ok with a path whose every motion is certified clear, its cost and
// the tip cube of each waypoint (cube_path); Failed past the budget or when no goal configuration is free;
// Timeout past the checker's deadline before a path (after one, the path unshortened). The random sequence is
// seeded from the query alone.
PlanResult planSampled(const Planner& planner, const PlanQuery& q, const ValidityChecker& validity,
                       const SamplingOptions& options = {});

}  // namespace roadmap
