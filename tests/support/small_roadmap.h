// The small roadmaps the planner and api tests run on: one per discretization and test executable, built on
// first use into the scratch area and kept to the end, with planners on one and on two threads.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>
#include <utility>

#include "roadmap/search/planner.h"
#include "roadmap/store/fingerprint.h"
#include "test_support.h"

namespace roadmap::testing {

struct SmallRoadmap {
  explicit SmallRoadmap(std::shared_ptr<const Roadmap> opened)
      : rm(std::move(opened)), planner(rm, &pool2), planner1(rm, &pool1) {}
  std::shared_ptr<const Roadmap> rm;
  ThreadPool pool1{1}, pool2{2};
  Planner planner, planner1;  // on pool2 and on pool1
};

inline SmallRoadmap& smallRoadmap(int samples = 10, double cube = 0.05) {
  static std::map<std::pair<int, double>, std::unique_ptr<SmallRoadmap>> built;
  std::unique_ptr<SmallRoadmap>& slot = built[{samples, cube}];
  if (!slot) {
    const std::string store = scratchDir("small-roadmap-" + std::to_string(samples) + "-" + std::to_string(cube));
    BuildOptions opt;
    opt.store_dir = store;
    setSamples(opt.disc, samples);
    opt.disc.cube_size = cube;
    buildRoadmap(opt);
    slot = std::make_unique<SmallRoadmap>(Roadmap::openNewest(store));
  }
  return *slot;
}

// The small roadmap of any robot (sections, geometry and discretization), built once per test program.
inline SmallRoadmap& smallRoadmapOf(const RobotDescription& robot, const Discretization& disc) {
  static std::map<std::string, std::unique_ptr<SmallRoadmap>> built;
  const std::string key = fingerprintHex(fingerprint(robot, disc));
  std::unique_ptr<SmallRoadmap>& slot = built[key];
  if (!slot) {
    const std::string store = scratchDir("small-roadmap-" + key);
    BuildOptions opt;
    opt.store_dir = store;
    opt.robot = robot;
    opt.disc = disc;
    buildRoadmap(opt);
    slot = std::make_unique<SmallRoadmap>(Roadmap::openNewest(store));
  }
  return *slot;
}

// A suite on the small roadmap of Samples per actuator and cubes of CubeMm millimetres, built before its first test.
template <int Samples = 10, int CubeMm = 50>
class SmallRoadmapTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { fixture(); }
  static SmallRoadmap& fixture() { return smallRoadmap(Samples, CubeMm / 1000.0); }
  const Roadmap& rm() const { return *fixture().rm; }
  const Planner& planner() const { return fixture().planner; }
};

}  // namespace roadmap::testing
