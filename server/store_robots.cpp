#include "roadmap/server/store_robots.h"

#include <algorithm>

namespace roadmap::server {

std::optional<RoadmapRecord> newestOfRobot(Catalog& catalog, const std::string& robot) {
  return catalog.newestComplete(robot);
}

// A store from before named robots reads as one robot, "default" (the catalog's doing, docs/spec.md 12.3).
StoreRobots readStoreRobots(const std::string& store_dir) {
  Catalog catalog(store_dir, false);
  StoreRobots out;
  out.default_robot = catalog.defaultRobot();
  for (const RobotRecord& r : catalog.robots()) out.robots.push_back({r.name, catalog.newestComplete(r.name)});
  // A default robot set before its first build is listed too: unready, without a roadmap.
  const bool listed = std::any_of(out.robots.begin(), out.robots.end(),
                                  [&](const StoreRobot& r) { return r.name == out.default_robot; });
  if (!listed) {
    out.robots.push_back({out.default_robot, std::nullopt});
    std::sort(out.robots.begin(), out.robots.end(),
              [](const StoreRobot& a, const StoreRobot& b) { return a.name < b.name; });
  }
  return out;
}

}  // namespace roadmap::server
