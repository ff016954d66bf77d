#include "roadmap/core/outcome.h"

namespace roadmap {

const char* statusName(PlanStatus status) {
  switch (status) {
    case PlanStatus::Ok:
      return "ok";
    case PlanStatus::NoPath:
      return "no_path";
    case PlanStatus::Failed:
      return "failed";
    case PlanStatus::Timeout:
      return "timeout";
  }
  return "failed";
}

const char* reasonName(PlanReason r) {
  switch (r) {
    case PlanReason::None:
      return "none";
    case PlanReason::GoalOutsideWorkspace:
      return "goal_outside_workspace";
    case PlanReason::GoalBlocked:
      return "goal_blocked";
    case PlanReason::StartInCollision:
      return "start_in_collision";
    case PlanReason::StartOutsideWorkspace:
      return "start_outside_workspace";
    case PlanReason::Disconnected:
      return "disconnected";
    case PlanReason::DirectionUnreachable:
      return "direction_unreachable";
    case PlanReason::LocalMinimum:
      return "local_minimum";
    case PlanReason::IterationLimit:
      return "iteration_limit";
    case PlanReason::Collision:
      return "collision";
    case PlanReason::DirectionMissed:
      return "direction_missed";
  }
  return "none";
}

}  // namespace roadmap
