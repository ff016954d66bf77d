// Path refinement (SPEC 10.2): a continuous local optimizer seeded by the exact layered
// answer. "cubes": one configuration per cube of the cube path, tip i inside cube i;
// "free": only the last tip in the goal cube, waypoints may be dropped. Every answer starts
// at the start configuration, keeps each section in its ellipse and actuator range, has a
// motion the certified check passes, and never costs more than the seed: if refinement
// cannot improve, the seed is returned. Single-threaded and deterministic (the deadline
// aside). Thread-safe: no shared state.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "roadmap/cube.h"
#include "roadmap/kinematics.h"
#include "roadmap/layered_relaxation.h"
#include "roadmap/obstacles.h"
#include "roadmap/robot.h"

namespace roadmap {

enum class RefineMode { None, Cubes, Free };
const char* refineModeName(RefineMode m);

// Certified check of the linear actuator-space motion a -> b (both ends included): true when clear.
using MotionCheck = std::function<bool(const ArmLengths& a, const ArmLengths& b)>;

// The certified motion check (checkMotion) for these obstacles; captures them by reference.
MotionCheck certifiedMotionCheck(const RobotDescription& robot, const ObstacleList& obstacles, double arm_radius);

struct RefineRequest {
  const RobotDescription* robot = nullptr;
  Discretization disc;
  Metric metric = Metric::Angles;
  RefineMode mode = RefineMode::Cubes;
  std::vector<ArmLengths> seed;      // the "none" answer; seed[0] is the start configuration
  std::vector<CubeKey> cube_path;    // one cube per seed waypoint
  std::vector<std::vector<ArmLengths>> extra_seeds;  // "free": more clear paths from the start to the goal cube
  const ObstacleList* obstacles = nullptr;
  double arm_radius = 0.0;
  MotionCheck motion_clear;          // required when there are obstacles
  std::string solver = "newton";     // "newton", "al" (L-BFGS inner loop), "slsqp" or "mma" (NLopt): the benchmark compares them
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
};

struct RefineResult {
  std::vector<ArmLengths> waypoints;
  std::vector<int> seed_index;  // per waypoint: its index in request.seed when it is that seed waypoint, else -1
  double cost = 0;              // the metric's cost of `waypoints`
  double seed_cost = 0;         // the metric's cost of request.seed
  bool improved = false;        // false: waypoints == seed
  int evaluations = 0;          // objective evaluations of the solver
  int motions_rejected = 0;     // optimized motions the certified check refused (then backed off)
  double ms = 0;
};

RefineResult refinePath(const RefineRequest& request);

// The metric's cost of a path of continuous configurations (the same weights as the planner's).
double pathCostOfLengths(const std::vector<ArmLengths>& path, const RobotDescription& robot, Metric metric);

}  // namespace roadmap
