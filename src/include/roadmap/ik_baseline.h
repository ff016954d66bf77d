// The paper's comparison planner (SPEC 5): damped least squares on the six
// actuator variables from the start configuration towards the goal point, kept
// inside every section's valid ellipse, obstacles as a penalty on 30 backbone
// points. The path is the sequence of iterates. Deliberately plain: it fails
// where such solvers fail (local minima, knots at maximum bending).
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "roadmap/kinematics.h"
#include "roadmap/layered_relaxation.h"
#include "roadmap/obstacles.h"
#include "roadmap/robot.h"

namespace roadmap {

struct IkOptions {
  int max_iterations = 500;
  double damping = 1e-4;         // Levenberg-Marquardt mu, added to the diagonal of J^T J
  double max_step = 0.002;       // largest change of one actuator length per iteration, metres
  double stall_step = 1e-7;      // below this step norm the solver is stuck
  double safety_margin = 0.01;   // obstacle penalty acts within this distance, metres
  double penalty_weight = 3.0;   // weight of the obstacle residuals against the goal residual
  double tolerance = 0.0;        // success radius around the goal; 0: d sqrt(3) of the discretization
  double timeout_ms = 10000.0;
};

struct IkResult {
  bool success = false;
  std::string reason;              // why it failed: local_minimum, iteration_limit, collision (anywhere along the
                                   // motion through the iterates, certified as in motion_check.h), timeout
  std::vector<ArmLengths> iterates;  // the path, starting with the start configuration
  double cost = 0;                 // sum of the metric's weights between consecutive iterates
  double final_error = 0;          // distance from the last tip to the goal
  double min_clearance = INFINITY; // certified along the motion through the iterates (<= 0: collides); +inf without obstacles
  int iterations = 0;
  double time_ms = 0;
};

IkResult runIkBaseline(const RobotDescription& robot, const Discretization& disc, const ArmLengths& start,
                       const Eigen::Vector3d& goal, const ObstacleList& obstacles, double arm_radius, Metric metric,
                       const IkOptions& options);

// The metric's point for continuous lengths (as for roadmap samples).
Feature featureOfLengths(const ArmLengths& lengths, const RobotDescription& robot, Metric metric);

}  // namespace roadmap
