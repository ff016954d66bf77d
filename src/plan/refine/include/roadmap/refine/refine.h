// Path refinement (docs/spec.md 10.2): a continuous local optimizer seeded by the exact layered
// answer. "cubes": one configuration per cube of the cube path, tip i inside cube i;
// "free": only the last tip in the goal cube, waypoints may be dropped. Every answer starts
// at the start configuration, keeps each section in its ellipse and actuator range, has a
// motion the certified check passes, and never costs more than the seed: if refinement
// cannot improve, the seed is returned. Single-threaded and deterministic (the deadline
// aside). Thread-safe: no shared state.
#pragma once

#include <optional>
#include <vector>

#include "roadmap/core/deadline.h"
#include "roadmap/core/metric.h"
#include "roadmap/core/tip_direction.h"
#include "roadmap/model/cube.h"
#include "roadmap/model/kinematics.h"
#include "roadmap/model/robot.h"
#include "roadmap/motion/validity.h"

namespace roadmap {

enum class RefineMode { None, Cubes, Free };
const char* refineModeName(RefineMode m);

namespace refine {
class PathProblem;
struct SolveOptions;
struct SolveReport;
}  // namespace refine
// A solver of the refinement's problem (path_solver.h); the product's is the augmented Lagrangian
// with a Gauss-Newton inner loop, the refinement benchmark plugs in others to compare.
using PathSolverFn = refine::SolveReport (*)(const refine::PathProblem&, std::vector<double>& x,
                                             const refine::SolveOptions&);

struct RefineRequest {
  const ValidityChecker* validity = nullptr;  // robot, ellipse, actuator range, obstacles, arm radius
  Discretization disc;                        // the cube size of cube_path
  Metric metric = Metric::Angles;
  RefineMode mode = RefineMode::Cubes;
  std::vector<ArmLengths> seed;                      // the "none" answer; seed[0] is the start configuration
  std::vector<CubeKey> cube_path;                    // one cube per seed waypoint
  std::vector<std::vector<ArmLengths>> extra_seeds;  // "free": more clear paths from the start to the goal cube
  PathSolverFn solver = nullptr;                     // nullptr: the product's solver
  Deadline deadline;
  // The goal direction (docs/spec.md 12.4): a constraint on the last waypoint's tip tangent, which every
  // answer keeps (the seed's last waypoint is in the goal layer, so it satisfies it).
  std::optional<TipDirection> end_direction;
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
