// The refinement as a smooth nonlinear program (docs/spec.md 10.2): the waypoints after the
// fixed start, each as the 2n scaled metric coordinates of an arm of n sections x = feature / M::kRefineScale
// (metric.h; periodic coordinates unwrapped along the path), so the metric cost is the plain sum of Euclidean segment
// lengths in x. Constraints, per waypoint, as c(x) <= 0: tip inside its box (when the waypoint has one), every section
// inside its calibrated ellipse and its actuator range, the metric's non-negative coordinate (angles: phi) >= 0.
// Obstacles enter as a penalty on the clearance of the arm at the waypoints and at the motion's midpoints. Immutable
// after construction; evaluation is thread-safe.
#pragma once

#include <memory>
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
  bool periodic[kMaxFeatureDims];                                              // M::periodic(k)
  void (*feature)(double l1, double l2, const ArcParams& arc, double out[2]);  // M::sectionFeature
  void (*bending)(const double x[2], double r, double w[2], double dw[2][2]);  // M::sectionBending
};
template <class M>
RefineMetric refineMetric() {
  RefineMetric m{M::kRefineScale, M::kRefineNonNegative, {}, &M::sectionFeature, &M::sectionBending};
  for (int k = 0; k < kMaxFeatureDims; ++k) m.periodic[k] = M::periodic(k);
  return m;
}

struct ProblemSpec {
  const RobotDescription* robot = nullptr;   // 1 to kMaxSections sections
  Discretization disc;                       // one sampling (actuator range) per section, and the cube size
  Metric metric = Metric::Angles;            // the product's metric (the two-argument constructor takes any)
  ArmLengths start;                          // as many sections as the robot's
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

// The program as the solvers see it, for an arm of n sections: varsPerWaypoint() = 2n variables and
// rowsPerWaypoint() = 7 + 6n constraint rows per waypoint, in this order: 6 tip, n ellipse, 4n range,
// n non-negative coordinate, 1 direction (unused rows: c = -1). makePathProblem builds the
// PathProblemOf<2n> of the spec's robot, the only kind there is.
class PathProblem {
 public:
  virtual ~PathProblem() = default;

  int sections() const { return sections_; }
  int varsPerWaypoint() const { return 2 * sections_; }
  int rowsPerWaypoint() const { return 7 + 6 * sections_; }
  int directionRow() const { return 6 + 6 * sections_; }
  int waypoints() const { return static_cast<int>(spec_.boxes.size()); }
  int dims() const { return varsPerWaypoint() * waypoints(); }
  int constraintCount() const { return rowsPerWaypoint() * waypoints(); }
  const ProblemSpec& spec() const { return spec_; }

  // Waypoints 1..n to x (thetas unwrapped from the start on) and back.
  virtual std::vector<double> encode(const std::vector<ArmLengths>& waypoints) const = 0;
  virtual std::vector<ArmLengths> decode(const double* x) const = 0;
  virtual ArmLengths decodeOne(const double* xk) const = 0;

  // Smoothed sum of segment lengths in x plus the obstacle penalty; grad may be null.
  virtual double objective(const double* x, double* grad) const = 0;
  // Constraint rows of waypoint k (0-based among the free ones): c[rowsPerWaypoint()],
  // jac[rowsPerWaypoint()][varsPerWaypoint()] (may be null).
  virtual void waypointConstraints(int k, const double* xk, double* c, double* jac) const = 0;
  // Largest violation max(0, c) over every row.
  double maxViolation(const double* x) const;

 private:
  template <int D>
  friend class PathProblemOf;
  explicit PathProblem(ProblemSpec spec);  // checks the spec against its robot

  ProblemSpec spec_;
  int sections_;
};

constexpr int kMaxRowsPerWaypoint = 7 + 6 * kMaxSections;

// The program of an arm of D / 2 sections (D = 2, 4, ..., 2 kMaxSections), in fixed-size types.
template <int D>
class PathProblemOf final : public PathProblem {
 public:
  static constexpr int kSections = D / 2;
  static constexpr int kRows = 7 + 3 * D;
  using Block = Eigen::Matrix<double, D, D>;

  PathProblemOf(ProblemSpec spec, RefineMetric metric);

  std::vector<double> encode(const std::vector<ArmLengths>& waypoints) const override;
  std::vector<ArmLengths> decode(const double* x) const override;
  ArmLengths decodeOne(const double* xk) const override;
  double objective(const double* x, double* grad) const override;
  void waypointConstraints(int k, const double* xk, double* c, double* jac) const override;

  // The metric part's Hessian, block tridiagonal: adds to diag[k] (waypoint k) and sub[k] (d^2 / dx_k dx_{k-1}).
  // Curvature is capped where a segment is shorter than kHessianFloor (the smoothing makes it unbounded).
  void addObjectiveHessian(const double* x, std::vector<Block>& diag, std::vector<Block>& sub) const;

 private:
  struct SectionMap;  // x -> w -> lengths of one section, with Jacobians
  SectionMap sectionMap(const double* x2, int section) const;
  double obstaclePenalty(const double* x, double* grad) const;
  // One obstacle's term of a probe: the section it is near, and for a point cloud the ball of its point
  // nearest that section, which stands in for it in the probe's finite differences.
  struct ProbeTerm {
    const Obstacle* obstacle;
    int section;
    std::optional<Sphere> ball;
  };
  double probePenalty(const ArmLengths& l, std::vector<ProbeTerm>* terms) const;
  double termsPenalty(const ArmLengths& l, const std::vector<ProbeTerm>& terms) const;

  RefineMetric metric_;
  double scale_;            // x = metric coordinate / scale_
  std::vector<double> x0_;  // the start in x
};

// Throws std::invalid_argument naming what does not fit: a robot of no or too many sections, a
// discretization or start of another section count, a probe list of another length than the boxes.
std::unique_ptr<PathProblem> makePathProblem(ProblemSpec spec);                       // spec.metric's traits
std::unique_ptr<PathProblem> makePathProblem(ProblemSpec spec, RefineMetric metric);  // refineMetric<M>()

}  // namespace roadmap::refine
