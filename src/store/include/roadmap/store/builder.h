// Enumeration of every discretized configuration into a new roadmap version
// of a store: sharded cube-indexed id arrays plus a catalog row (docs/spec.md 6).
#pragma once

#include <functional>
#include <string>

#include "roadmap/model/robot.h"
#include "roadmap/store/catalog.h"

namespace roadmap {

// A shard holds at most this many configuration ids by default (256 MiB of ids).
constexpr uint64_t kDefaultShardIds = 64ull << 20;

struct BuildOptions {
  std::string store_dir;
  std::string robot_name = kDefaultRobotName;  // the robot whose new version this is (docs/spec.md 12.3)
  RobotDescription robot;
  Discretization disc;
  int threads = 0;                        // 0: every core
  uint64_t shard_ids = kDefaultShardIds;  // at most this many ids per shard (a bigger cube gets its own)
  // Called from the building thread with the finished fraction in [0, 1] and a stage name.
  std::function<void(double fraction, const char* stage)> progress;
  // Called with what the build did to the store besides building (catalog recovery); default: stderr.
  std::function<void(const std::string& notice)> notice;
};

struct BuildResult {
  RoadmapRecord record;  // as published in the catalog
  uint64_t bytes_on_disk = 0;
};

// Builds and atomically publishes a new roadmap. First, an unreadable catalog is moved aside and rebuilt
// from the roadmap directories that verify (roadmap/store/maintenance.h). On failure the catalog row is
// marked 'failed', the temporary directory removed, and the exception rethrown.
// The ids of each cube are in increasing order, so the files are byte-identical
// for any thread count.
BuildResult buildRoadmap(const BuildOptions& options);

// What buildRoadmap is expected to hold in memory at its peak (resident bytes): the id array (4 bytes per
// configuration), each thread's cube counts over the enclosing grid, the cube offsets, and a fixed base for
// the program itself. An upper bound of the measured peak (docs/fleet.md).
uint64_t estimateBuildPeakBytes(const RobotDescription& robot, const Discretization& disc, int threads);

}  // namespace roadmap
