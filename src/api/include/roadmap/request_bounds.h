// What a caller bounds one request by, passed explicitly from the transport through the engine to every
// stage (after OMPL's PlannerTerminationCondition handed to solve()): when the request arrived, so that its
// deadline counts from its first byte and parsing spends from it too; the caller's own bound (a client that
// went away, a batch's total time); and the trajectory points a batch has left. A value type; thread-safe
// to share (the point budget is atomic).
#pragma once

#include "roadmap/deadline.h"
#include "roadmap/trajectory_json.h"

namespace roadmap {

struct RequestBounds {
  Deadline::Clock::time_point arrived = Deadline::Clock::now();
  Deadline outer;                                    // never expires unless the caller says so
  TrajectoryPointBudget* trajectory_points = nullptr;  // a batch's, shared by its queries; nullptr: none

  // The request's deadline: `timeout_ms` after its arrival, and never past the outer bound.
  Deadline after(double timeout_ms) const { return Deadline::afterMs(timeout_ms, arrived).min(outer); }
};

}  // namespace roadmap
