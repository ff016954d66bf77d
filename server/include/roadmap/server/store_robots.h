// The robots of a store as the server sees them (docs/spec.md 12.3): each name with its newest complete
// roadmap, read from the catalog in one pass.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "roadmap/store/catalog.h"

namespace roadmap::server {

struct StoreRobot {
  std::string name;
  std::optional<RoadmapRecord> newest;  // nullopt: the robot has no complete roadmap
};

struct StoreRobots {
  std::string default_robot;
  std::vector<StoreRobot> robots;  // sorted by name
};

// Throws std::runtime_error naming the catalog when it cannot be read.
StoreRobots readStoreRobots(const std::string& store_dir);
// The newest complete roadmap of `robot`, or nullopt (also for a robot the store does not hold).
std::optional<RoadmapRecord> newestOfRobot(Catalog& catalog, const std::string& robot);

}  // namespace roadmap::server
