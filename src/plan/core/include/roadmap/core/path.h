// A path through configuration space, as both planners return it (after OMPL's
// PathGeometric): waypoints as actuator lengths, each with the roadmap configuration it is,
// if it is one (the IK baseline's iterates are not). Motion between consecutive waypoints
// is linear in the actuator variables (docs/spec.md 10.1).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "roadmap/core/metric.h"
#include "roadmap/model/kinematics.h"

namespace roadmap {

struct Waypoint {
  ArmLengths lengths;
  std::optional<uint32_t> id;  // the roadmap configuration, if the waypoint is one
};

struct Path {
  std::vector<Waypoint> waypoints;

  size_t size() const { return waypoints.size(); }
  bool empty() const { return waypoints.empty(); }
  // The roadmap ids of the waypoints; precondition: every waypoint has one.
  std::vector<uint32_t> roadmapIds() const;
};

// The sum of the metric's edge weights between consecutive waypoints (the cost both
// planners report for the path they return).
double pathCost(const Path& path, const RobotDescription& robot, Metric metric);

}  // namespace roadmap
