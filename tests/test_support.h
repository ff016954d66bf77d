// Helpers shared by the tests: scratch directories and small roadmaps built at test time.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <random>
#include <string>

#include "roadmap/builder.h"

namespace roadmap::testing {

// A fresh, empty directory under the build tree's scratch area, left for inspection.
inline std::string scratchDir(const std::string& name) {
  std::string base = std::string(ROADMAP_TEST_SCRATCH) + "/" + name + "-" + std::to_string(getpid());
  std::string cmd = "rm -rf '" + base + "' && mkdir -p '" + base + "'";
  if (std::system(cmd.c_str()) != 0) std::abort();
  return base;
}

inline BuildResult buildSmall(const std::string& store, int samples, int threads = 2,
                              uint64_t shard_ids = kDefaultShardIds, RobotDescription robot = {}) {
  BuildOptions opt;
  opt.store_dir = store;
  opt.robot = robot;
  opt.disc.samples_per_actuator = samples;
  opt.threads = threads;
  opt.shard_ids = shard_ids;
  return buildRoadmap(opt);
}

}  // namespace roadmap::testing
