// What a caller bounds one request by, passed explicitly from the transport through the engine to every
// stage (after OMPL's PlannerTerminationCondition handed to solve()): when the request arrived, so that its
// deadline counts from its first byte and parsing spends from it too; the caller's own bound (a client that
// went away, a batch's total time); the trajectory points a batch has left; and whose scenes it sees. A
// value type; thread-safe to share (the point budget is atomic).
#pragma once

#include <string>

#include "roadmap/core/deadline.h"
#include "roadmap/pipeline/answer_trajectory.h"

namespace roadmap {

struct RequestBounds {
  Deadline::Clock::time_point arrived = Deadline::Clock::now();
  Deadline outer;                                      // never expires unless the caller says so
  TrajectoryPointBudget* trajectory_points = nullptr;  // a batch's, shared by its queries; nullptr: none
  // Whose scenes the request sees and writes: its token's client (docs/http.md "Access control"); ""
  // without access control, one space shared by every caller.
  std::string client;

  // The request's deadline: `timeout_ms` after its arrival, and never past the outer bound.
  Deadline after(double timeout_ms) const { return Deadline::afterMs(timeout_ms, arrived).min(outer); }
};

}  // namespace roadmap
