// Helpers shared by the tests: scratch directories and small roadmaps built at test time.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <exception>
#include <functional>
#include <random>
#include <string>

#include "arm_setup.h"
#include "roadmap/core/metric.h"
#include "roadmap/model/kinematics.h"
#include "roadmap/store/builder.h"

namespace roadmap::testing {

// A fresh, empty directory under the build tree's scratch area, left for inspection.
inline std::string scratchDir(const std::string& name) {
  std::string base = std::string(ROADMAP_TEST_SCRATCH) + "/" + name + "-" + std::to_string(getpid());
  std::string cmd = "rm -rf '" + base + "' && mkdir -p '" + base + "'";
  if (std::system(cmd.c_str()) != 0) std::abort();
  return base;
}

// What `f` throws, as its message; "" when it throws nothing.
inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

inline BuildResult buildSmall(const std::string& store, int samples, int threads = 2,
                              uint64_t shard_ids = kDefaultShardIds, RobotDescription robot = {}) {
  BuildOptions opt;
  opt.store_dir = store;
  opt.robot = robot;
  opt.disc.sections = PerSection<SectionSampling>(robot.sectionCount());
  setSamples(opt.disc, samples);
  opt.threads = threads;
  opt.shard_ids = shard_ids;
  return buildRoadmap(opt);
}

// Edge weight straight from the actuator lengths, not from the planner's features: the tests'
// independent reference for costs.
inline double referenceWeight(const ArmLengths& a, const ArmLengths& b, Metric metric, double r) {
  double sum = 0;
  for (int i = 0; i < a.size(); ++i) {
    if (metric == Metric::Actuator) {
      double d1 = a[i][0] - b[i][0], d2 = a[i][1] - b[i][1];
      double d3 = -(a[i][0] + a[i][1]) + (b[i][0] + b[i][1]);
      sum += d1 * d1 + d2 * d2 + d3 * d3;
    } else {
      ArcParams x = arcFromLengths(a[i][0], a[i][1], r), y = arcFromLengths(b[i][0], b[i][1], r);
      double dt = std::remainder(x.theta - y.theta, 2 * M_PI);
      sum += dt * dt + (x.phi - y.phi) * (x.phi - y.phi);
    }
  }
  return std::sqrt(sum);
}

}  // namespace roadmap::testing
