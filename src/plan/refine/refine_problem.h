// The refinement as a smooth nonlinear program (docs/spec.md 10.2): the waypoints after the
// fixed start, each as 6 scaled metric coordinates x = feature / M::kRefineScale (metric.h;
// periodic coordinates unwrapped along the path), so the metric cost is the plain sum of
// Euclidean segment lengths in x. Constraints, per waypoint, as c(x) <= 0: tip inside its box
// (when the waypoint has one), every section inside the calibrated ellipse and the actuator
// range, the metric's non-negative coordinate (angles: phi) >= 0. Obstacles enter as a penalty on the
// clearance of the arm at the waypoints and at the motion's midpoints.
// Immutable after construction; evaluation is thread-safe.
#pragma once

#include <optional>
#include <vector>

#include "refine_kinematics.h"
#include "roadmap/collision/obstacles.h"
#include "roadmap/core/metric.h"

namespace roadmap::refine {

struct TipBox {
  Eigen::Vector3d lo, hi;
};

// What the program needs of a metric's traits M, as values (refineMetric<M>()).
struct RefineMetric {
  double scale;                                                                // M::kRefineScale
  int non_negative;                                                            // M::kRefineNonNegative
  bool periodic[kFeatureDims];                                                 // M::periodic(k)
  void (*feature)(double l1, double l2, const ArcParams& arc, double out[2]);  // M::sectionFeature
  void (*bending)(const double x[2], double r, double w[2], double dw[2][2]);  // M::sectionBending
};
template <class M>
RefineMetric refineMetric() {
  RefineMetric m{M::kRefineScale, M::kRefineNonNegative, {}, &M::sectionFeature, &M::sectionBending};
  for (int k = 0; k < kFeatureDims; ++k) m.periodic[k] = M::periodic(k);
  return m;
}

struct ProblemSpec {
  const RobotDescription* robot = nullptr;
  Discretization disc;
  Metric metric = Metric::Angles;  // the product's metric (the two-argument constructor takes any)
  ArmLengths start;
  std::vector<std::optional<TipBox>> boxes;  // one per free waypoint (waypoints 1..n)
  const ObstacleList* obstacles = nullptr;
  double arm_radius = 0.0;
  double obstacle_margin = 0.004;  // the penalty acts below this clearance, metres
  double obstacle_weight = 1.0;
  std::vector<char> probe;   // per free waypoint: probe it and the motion into it (empty: all)
  double tip_margin = 1e-3;  // fraction of the cube edge kept inside each box face
  // The last waypoint's tip tangent t within the goal direction's tolerance: cos_tolerance - t . d <= 0
  // (docs/spec.md 12.4); a small margin keeps the answer inside under the final check's rounding.
  std::optional<Eigen::Vector3d> end_direction;
  double end_cos_tolerance = -1.0;
  double direction_margin = 1e-4;
};

class PathProblem {
 public:
  static constexpr int kPerWaypoint = 25;  // 6 tip, 3 ellipse, 12 range, 3 phi, 1 direction rows (unused rows: c = -1)

  explicit PathProblem(ProblemSpec spec);              // spec.metric's traits
  PathProblem(ProblemSpec spec, RefineMetric metric);  // any metric's: refineMetric<M>()

  int waypoints() const { return static_cast<int>(spec_.boxes.size()); }
  int dims() const { return 6 * waypoints(); }
  int constraintCount() const { return kPerWaypoint * waypoints(); }
  const ProblemSpec& spec() const { return spec_; }

  // Waypoints 1..n to x (thetas unwrapped from the start on) and back.
  std::vector<double> encode(const std::vector<ArmLengths>& waypoints) const;
  std::vector<ArmLengths> decode(const double* x) const;
  ArmLengths decodeOne(const double* xk) const;

  // Smoothed sum of segment lengths in x plus the obstacle penalty; grad may be null.
  double objective(const double* x, double* grad) const;
  // The metric part's Hessian, block tridiagonal: adds to D[k] (waypoint k) and B[k] (d^2 / dx_k dx_{k-1}).
  // Curvature is capped where a segment is shorter than kHessianFloor (the smoothing makes it unbounded).
  using Block = Eigen::Matrix<double, 6, 6>;
  void addObjectiveHessian(const double* x, std::vector<Block>& D, std::vector<Block>& B) const;
  // Constraint rows of waypoint k (0-based among the free ones): c[kPerWaypoint], jac[kPerWaypoint][6] (may be null).
  void waypointConstraints(int k, const double* xk, double* c, double* jac) const;
  // Largest violation max(0, c) over every row.
  double maxViolation(const double* x) const;

 private:
  struct SectionMap;  // x -> w -> lengths of one section, with Jacobians
  SectionMap sectionMap(const double* x2) const;
  double obstaclePenalty(const double* x, double* grad) const;
  double probePenalty(const ArmLengths& l) const;

  ProblemSpec spec_;
  RefineMetric metric_;
  double scale_;            // x = metric coordinate / scale_
  std::vector<double> x0_;  // the start in x
};

}  // namespace roadmap::refine
