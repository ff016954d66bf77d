#include "roadmap/ik/ik_baseline.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace roadmap {

namespace {

// The solver's vectors are fixed-size over the arm's 2n lengths (n sections), one instance per n.
template <int D>
using Vec = Eigen::Matrix<double, D, 1>;
constexpr int kPointsPerSection = 10;  // the paper's 30 backbone points (three sections)

template <int D>
ArmLengths toLengths(const Vec<D>& q) {
  ArmLengths l(D / 2);
  for (int i = 0; i < D / 2; ++i) l[i] = {q[2 * i], q[2 * i + 1]};
  return l;
}

// Pulls (l1, l2) back along the ray to the origin onto the valid ellipse and into the range.
template <int D>
void project(Vec<D>& q, const RobotDescription& robot, const Discretization& disc) {
  for (int i = 0; i < D / 2; ++i) {
    double& l1 = q[2 * i];
    double& l2 = q[2 * i + 1];
    const SectionSampling& range = disc.sections[i];
    const Ellipse& ellipse = robot.sections[i].ellipse;
    l1 = std::clamp(l1, range.length_min, range.length_max);
    l2 = std::clamp(l2, range.length_min, range.length_max);
    if (ellipse(l1, l2) >= 0) continue;
    double lo = 0, hi = 1;  // g(0, 0) = f > 0 for any valid ellipse
    for (int k = 0; k < 60; ++k) {
      double mid = 0.5 * (lo + hi);
      (ellipse(mid * l1, mid * l2) >= 0 ? lo : hi) = mid;
    }
    l1 *= lo;
    l2 *= lo;
  }
}

template <int D>
class Residual {
 public:
  Residual(const RobotDescription& robot, const Eigen::Vector3d& goal, const ObstacleList& obstacles, double arm_radius,
           const IkOptions& opt)
      : robot_(robot), goal_(goal), obstacles_(obstacles), arm_radius_(arm_radius), opt_(opt) {}

  int size() const {
    return 3 + (opt_.direction ? 3 : 0) + static_cast<int>(obstacles_.size()) * (D / 2) * kPointsPerSection;
  }

  Eigen::VectorXd operator()(const Vec<D>& q) const {
    Eigen::VectorXd r(size());
    ArmPose pose = forwardKinematics(toLengths<D>(q), robot_);
    r.head<3>() = pose.tip - goal_;
    int k = 3;
    if (opt_.direction) {
      r.segment<3>(3) = opt_.direction_weight * (tipTangent(pose) - opt_.direction->unit);
      k = 6;
    }
    if (!obstacles_.empty()) {
      std::vector<Eigen::Vector3d> pts = backbonePoints(pose, robot_, kPointsPerSection);
      double w = std::sqrt(opt_.penalty_weight);
      for (const auto& ob : obstacles_)
        for (size_t p = 1; p < pts.size(); ++p) {
          // Beyond the margin the residual is 0: the cheap test says so without the nearest point.
          if (ob->fartherThan(pts[p], arm_radius_ + opt_.safety_margin)) {
            r[k++] = 0.0;
            continue;
          }
          double gap = ob->distanceToPoint(pts[p]) - arm_radius_;
          r[k++] = gap < opt_.safety_margin ? w * (opt_.safety_margin - gap) : 0.0;
        }
    }
    return r;
  }

 private:
  const RobotDescription& robot_;
  Eigen::Vector3d goal_;
  const ObstacleList& obstacles_;
  double arm_radius_;
  const IkOptions& opt_;
};

// One damped least-squares step from q, clipped to max_step per actuator.
template <int D>
Vec<D> dampedStep(const Residual<D>& residual, const Vec<D>& q, const Eigen::VectorXd& r, const IkOptions& opt) {
  const double h = 1e-7;
  Eigen::MatrixXd J(r.size(), D);
  for (int k = 0; k < D; ++k) {
    Vec<D> a = q, b = q;
    a[k] += h;
    b[k] -= h;
    J.col(k) = (residual(a) - residual(b)) / (2 * h);
  }
  Eigen::Matrix<double, D, D> A = J.transpose() * J;
  A.diagonal().array() += opt.damping;
  Vec<D> step = -A.ldlt().solve(J.transpose() * r);
  double largest = step.cwiseAbs().maxCoeff();
  if (largest > opt.max_step) step *= opt.max_step / largest;
  return step;
}

template <int D>
IkResult runIk(const ValidityChecker& validity, const Discretization& disc, const ArmLengths& start,
               const Eigen::Vector3d& goal, Metric metric, const IkOptions& opt) {
  using Clock = std::chrono::steady_clock;
  auto t0 = Clock::now();
  const RobotDescription& robot = validity.robot();
  const double tolerance = opt.tolerance > 0 ? opt.tolerance : disc.cube_size * std::sqrt(3.0);
  // Stop a little inside the success radius, as a user of such a solver would.
  const double target_error = 0.25 * tolerance;
  IkResult res;
  Vec<D> q;
  for (int i = 0; i < D / 2; ++i) {
    q[2 * i] = start[i][0];
    q[2 * i + 1] = start[i][1];
  }
  Residual<D> residual(robot, goal, validity.obstacles(), validity.armRadius(), opt);
  // Stop a little inside the direction's tolerance too (at most half of it, and within 1 degree of it).
  auto aimed = [&](const Vec<D>& x) {
    const double err = opt.direction->errorDeg(tipTangent(forwardKinematics(toLengths<D>(x), robot)));
    return err <= std::max(0.5 * opt.direction->tolerance_deg, opt.direction->tolerance_deg - 1.0);
  };
  res.path.waypoints.push_back({toLengths<D>(q), std::nullopt});
  bool timed_out = false;
  for (;;) {
    Eigen::VectorXd r = residual(q);
    res.final_error = r.head<3>().norm();
    if (res.final_error <= target_error && (!opt.direction || aimed(q))) break;
    if (res.iterations >= opt.max_iterations) {
      res.reason = PlanReason::IterationLimit;
      break;
    }
    if (opt.deadline.expired()) {
      timed_out = true;
      break;
    }
    Vec<D> next = q + dampedStep<D>(residual, q, r, opt);
    project(next, robot, disc);
    ++res.iterations;
    if ((next - q).norm() < opt.stall_step) {
      res.reason = PlanReason::LocalMinimum;
      break;
    }
    q = next;
    res.path.waypoints.push_back({toLengths<D>(q), std::nullopt});
  }
  const ArmPose final_pose = forwardKinematics(toLengths<D>(q), robot);
  res.final_error = (final_pose.tip - goal).norm();
  res.final_tangent = tipTangent(final_pose);
  if (res.reason == PlanReason::None && !timed_out && res.final_error > tolerance)
    res.reason = PlanReason::LocalMinimum;
  // The tip reached the goal but points elsewhere: reported as such, whatever stopped the solver.
  if (opt.direction && !timed_out && res.final_error <= tolerance && !opt.direction->accepts(res.final_tangent))
    res.reason = PlanReason::DirectionMissed;
  // The verdict covers the motion between iterates, not only the iterates (docs/spec.md 10.1). Past the
  // deadline there is no verdict to give (the answer is deadline_exceeded): the certified check of the
  // whole motion, which may take seconds beside large clouds, is not started.
  if (!timed_out) {
    std::vector<ArmLengths> iterates;
    for (const Waypoint& w : res.path.waypoints) iterates.push_back(w.lengths);
    MotionClearance motion = validity.pathClearance(iterates, opt.deadline);
    res.min_clearance = motion.min_clearance;
    if (motion.timed_out) {
      timed_out = true;
    } else if (!motion.clear) {  // a collision is the verdict, whatever else stopped the solver
      res.reason = PlanReason::Collision;
      timed_out = false;
    }
  }
  res.status = timed_out ? PlanStatus::Timeout : res.reason == PlanReason::None ? PlanStatus::Ok : PlanStatus::Failed;
  for (const Waypoint& w : res.path.waypoints)
    res.cube_path.push_back(cubeOf(forwardKinematics(w.lengths, robot).tip, disc.cube_size));
  res.cost = pathCost(res.path, robot, metric);
  res.time_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return res;
}

}  // namespace

IkResult runIkBaseline(const ValidityChecker& validity, const Discretization& disc, const ArmLengths& start,
                       const Eigen::Vector3d& goal, Metric metric, const IkOptions& opt) {
  return withSectionCount(validity.robot().sectionCount(), [&](auto n) {
    return runIk<2 * decltype(n)::value>(validity, disc, start, goal, metric, opt);
  });
}

}  // namespace roadmap
