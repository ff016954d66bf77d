// How a planner's query ended: one vocabulary for the roadmap planner and the IK baseline
// (after OMPL's PlannerStatus), with the names the answers use.
#pragma once

namespace roadmap {

enum class PlanStatus {
  Ok,       // a path
  NoPath,   // proven: no path exists (roadmap planner; see the reason)
  Failed,   // the solver stopped without reaching the goal (IK baseline; see the reason)
  Timeout,  // the deadline passed first
};

enum class PlanReason {
  None,
  // Why there is no path (docs/spec.md 4.8), plus start_outside_workspace for a start point in an empty cube.
  GoalOutsideWorkspace,
  GoalBlocked,
  StartInCollision,
  StartOutsideWorkspace,
  Disconnected,
  DirectionUnreachable,  // no configuration of the goal cube has its tip tangent within the tolerance
                         // (docs/spec.md 12.4)
  // Why the IK baseline failed.
  LocalMinimum,
  IterationLimit,
  Collision,
  DirectionMissed,  // the tip reached the goal, its tangent outside the direction's tolerance
};

// "ok", "no_path", "failed", "timeout"
const char* statusName(PlanStatus status);
// "goal_blocked", "local_minimum", ...; "none" for None
const char* reasonName(PlanReason reason);

}  // namespace roadmap
