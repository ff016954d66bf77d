#include "roadmap_server/store_robots.h"

namespace roadmap::server {

// A store from before named robots reads as one robot, "default" (docs/spec.md 12.3).
namespace {
constexpr const char* kDefaultRobot = "default";
}

std::optional<RoadmapRecord> newestOfRobot(Catalog& catalog, const std::string& robot) {
  if (robot != kDefaultRobot) return std::nullopt;
  return catalog.newestComplete();
}

StoreRobots readStoreRobots(const std::string& store_dir) {
  Catalog catalog(store_dir, false);
  StoreRobots out;
  out.default_robot = kDefaultRobot;
  out.robots.push_back({kDefaultRobot, newestOfRobot(catalog, kDefaultRobot)});
  return out;
}

}  // namespace roadmap::server
