// The paper's comparison planner (docs/spec.md 5): damped least squares on the six
// actuator variables from the start configuration towards the goal point, kept
// inside every section's valid ellipse, obstacles as a penalty on 30 backbone
// points. The path is the sequence of iterates. Deliberately plain: it fails
// where such solvers fail (local minima, knots at maximum bending).
#pragma once

#include <optional>
#include <vector>

#include "roadmap/core/deadline.h"
#include "roadmap/core/metric.h"
#include "roadmap/core/outcome.h"
#include "roadmap/core/path.h"
#include "roadmap/core/tip_direction.h"
#include "roadmap/model/cube.h"
#include "roadmap/model/kinematics.h"
#include "roadmap/model/robot.h"
#include "roadmap/motion/validity.h"

namespace roadmap {

struct IkOptions {
  int max_iterations = 500;
  double damping = 1e-4;        // Levenberg-Marquardt mu, added to the diagonal of J^T J
  double max_step = 0.002;      // largest change of one actuator length per iteration, metres
  double stall_step = 1e-7;     // below this step norm the solver is stuck
  double safety_margin = 0.01;  // obstacle penalty acts within this distance, metres
  double penalty_weight = 3.0;  // weight of the obstacle residuals against the goal residual
  double tolerance = 0.0;       // success radius around the goal; 0: d sqrt(3) of the discretization
  Deadline deadline;            // checked every iteration
  // A goal direction (docs/spec.md 12.4): the residual gains direction_weight * (t - d), t the tip tangent;
  // success also needs t within the tolerance (else reason DirectionMissed).
  std::optional<TipDirection> direction;
  double direction_weight = 0.05;  // metres of tip error per unit of tangent difference
};

struct IkResult {
  PlanStatus status = PlanStatus::Failed;  // Ok, Failed or Timeout
  PlanReason reason = PlanReason::None;    // for Failed: LocalMinimum, IterationLimit, DirectionMissed or Collision
                                           // (anywhere along the motion through the iterates, motion_check.h)
  Path path;                               // the iterates (no roadmap ids), starting with the start configuration
  std::vector<CubeKey> cube_path;          // the cube of each iterate's tip
  double cost = 0;                         // pathCost(path)
  double final_error = 0;                  // distance from the last tip to the goal
  Eigen::Vector3d final_tangent = Eigen::Vector3d::UnitZ();  // the last iterate's tip tangent
  double min_clearance =
      INFINITY;  // certified along the motion through the iterates (<= 0: collides); +inf without obstacles
  int iterations = 0;
  double time_ms = 0;
};

// Obstacles, arm radius and the robot come from `validity`; the actuator range from `disc`.
IkResult runIkBaseline(const ValidityChecker& validity, const Discretization& disc, const ArmLengths& start,
                       const Eigen::Vector3d& goal, Metric metric, const IkOptions& options);

}  // namespace roadmap
