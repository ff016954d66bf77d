#include "roadmap/core/path.h"

namespace roadmap {

std::vector<uint32_t> Path::roadmapIds() const {
  std::vector<uint32_t> ids;
  ids.reserve(waypoints.size());
  for (const Waypoint& w : waypoints) ids.push_back(w.id.value());
  return ids;
}

double pathCost(const Path& path, const RobotDescription& robot, Metric metric) {
  double cost = 0;
  for (size_t i = 1; i < path.size(); ++i)
    cost = cost + edgeWeight(featureOfLengths(path.waypoints[i - 1].lengths, robot, metric),
                             featureOfLengths(path.waypoints[i].lengths, robot, metric), metric);
  return cost;
}

}  // namespace roadmap
