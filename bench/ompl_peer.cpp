#include "ompl_peer.h"

#include <chrono>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "roadmap/model/cube.h"
#include "roadmap/motion/motion_check.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace roadmap::bench {

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kMaxGoalStates = 4;
constexpr int kMaxGoalSeeds = 40;
constexpr double kGoalBudget = 0.25;  // share of the deadline spent looking for goal states at most

// A state is the 2n lengths (l1, l2) of the n sections, from the base.
ArmLengths lengthsOf(const ob::State* s, int sections) {
  const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  ArmLengths l(sections);
  for (int j = 0; j < sections; ++j) l[j] = {v[2 * j], v[2 * j + 1]};
  return l;
}
void setLengths(ob::State* s, const ArmLengths& l) {
  double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  for (int j = 0; j < l.size(); ++j) {
    v[2 * j] = l[j][0];
    v[2 * j + 1] = l[j][1];
  }
}

struct Problem {
  const RobotDescription& robot;
  const Discretization& disc;
  const ObstacleList& obstacles;
  double arm_radius;

  int sections() const { return robot.sectionCount(); }
  bool valid(const ArmLengths& l) const {
    for (int j = 0; j < l.size(); ++j) {
      const SectionLengths& s = l[j];
      const SectionSampling& d = disc.sections[j];
      if (robot.sections[j].ellipse(s[0], s[1]) < 0 || s[0] < d.length_min || s[0] > d.length_max ||
          s[1] < d.length_min || s[1] > d.length_max)
        return false;
    }
    return obstacles.empty() || !inCollision(forwardKinematics(l, robot), robot, obstacles, arm_radius);
  }
};

// OMPL's motion validator contract: s1 is valid; the motion (and s2) must be.
class CertifiedMotionValidator : public ob::MotionValidator {
 public:
  CertifiedMotionValidator(const ob::SpaceInformationPtr& si, const Problem& p) : ob::MotionValidator(si), p_(p) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    bool ok = clear(lengthsOf(s1, p_.sections()), lengthsOf(s2, p_.sections()));
    (ok ? valid_ : invalid_)++;
    return ok;
  }

  // The longest certified prefix, by bisection on the motion parameter.
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    if (checkMotion(s1, s2)) return true;
    ArmLengths a = lengthsOf(s1, p_.sections()), b = lengthsOf(s2, p_.sections());
    double lo = 0, hi = 1;
    for (int k = 0; k < 16; ++k) {
      double mid = 0.5 * (lo + hi);
      (clear(a, interpolateLengths(a, b, mid)) ? lo : hi) = mid;
    }
    if (last_valid.first) setLengths(last_valid.first, interpolateLengths(a, b, lo));
    last_valid.second = lo;
    return false;
  }

 private:
  // The ellipse is convex and the range a box: valid ends make a valid motion, collisions aside.
  bool clear(const ArmLengths& a, const ArmLengths& b) const {
    if (!p_.valid(b)) return false;
    return certifyMotion(a, b, p_.robot, p_.obstacles, p_.arm_radius).clear;
  }
  const Problem& p_;
};

// Goal configurations: IK towards the goal cube's centre, stopped inside the cube's inscribed ball, from the
// start and then from random valid configurations.
void addGoalStates(const og::SimpleSetup& ss, ob::GoalStates& goals, const Problem& p, const ArmLengths& start,
                   const Eigen::Vector3d& goal, Metric metric, Clock::time_point until) {
  const double d = p.disc.cube_size;
  const CubeKey cube = cubeOf(goal, d);
  const Eigen::Vector3d centre = cubeCenter(cube, d);
  IkOptions opt;
  opt.tolerance = 0.49 * d;
  ob::StateSamplerPtr sampler = ss.getSpaceInformation()->allocStateSampler();
  ob::ScopedState<> seed_state(ss.getStateSpace());
  for (int seed = 0; seed < kMaxGoalSeeds && goals.getStateCount() < kMaxGoalStates && Clock::now() < until; ++seed) {
    ArmLengths seed_lengths = start;
    if (seed > 0) {
      do sampler->sampleUniform(seed_state.get());
      while (!p.valid(lengthsOf(seed_state.get(), p.sections())));
      seed_lengths = lengthsOf(seed_state.get(), p.sections());
    }
    opt.deadline = Deadline(until);
    const ValidityChecker validity(p.robot, p.disc, p.obstacles, p.arm_radius);
    IkResult k = runIkBaseline(validity, p.disc, seed_lengths, centre, metric, opt);
    const ArmLengths& end = k.path.waypoints.back().lengths;
    if (!p.valid(end) || !(cubeOf(forwardKinematics(end, p.robot).tip, d) == cube)) continue;
    ob::ScopedState<> g(ss.getStateSpace());
    setLengths(g.get(), end);
    goals.addState(g);
  }
}

double pathCostOf(const og::PathGeometric& path, const RobotDescription& robot, Metric metric) {
  Path p;
  for (size_t i = 0; i < path.getStateCount(); ++i)
    p.waypoints.push_back({lengthsOf(path.getState(i), robot.sectionCount()), std::nullopt});
  return pathCost(p, robot, metric);
}

double secondsUntil(Clock::time_point t) {
  return std::max(0.0, std::chrono::duration<double>(t - Clock::now()).count());
}

}  // namespace

void seedOmplPeer(uint32_t seed) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed);
}

PeerResult runOmplPeer(const Roadmap& rm, const ArmLengths& start, const Eigen::Vector3d& goal,
                       const ObstacleList& obstacles, double arm_radius, Metric metric, double deadline_ms) {
  const auto t0 = Clock::now();
  const auto deadline = t0 + std::chrono::microseconds(static_cast<int64_t>(deadline_ms * 1000));
  const Problem problem{rm.robot(), rm.record().disc, obstacles, arm_radius};
  PeerResult out;

  auto space = std::make_shared<ob::RealVectorStateSpace>(2 * problem.sections());
  ob::RealVectorBounds bounds(2 * problem.sections());
  for (int j = 0; j < problem.sections(); ++j)
    for (int k = 0; k < 2; ++k) {
      bounds.setLow(2 * j + k, problem.disc.sections[j].length_min);
      bounds.setHigh(2 * j + k, problem.disc.sections[j].length_max);
    }
  space->setBounds(bounds);
  og::SimpleSetup ss(space);
  const ob::SpaceInformationPtr& si = ss.getSpaceInformation();
  ss.setStateValidityChecker(
      [&problem](const ob::State* s) { return problem.valid(lengthsOf(s, problem.sections())); });
  auto validator = std::make_shared<CertifiedMotionValidator>(si, problem);
  si->setMotionValidator(validator);
  ss.setPlanner(std::make_shared<og::RRTConnect>(si));
  ob::ScopedState<> s(space);
  setLengths(s.get(), start);
  ss.setStartState(s);
  auto goals = std::make_shared<ob::GoalStates>(si);
  const auto goal_until = t0 + std::chrono::microseconds(static_cast<int64_t>(kGoalBudget * deadline_ms * 1000));
  addGoalStates(ss, *goals, problem, start, goal, metric, goal_until);
  out.goal_samples = goals->getStateCount();
  auto finish = [&](const char* status) {
    out.status = status;
    out.time_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    out.motions_checked = validator->getValidMotionCount() + validator->getInvalidMotionCount();
    return out;
  };
  if (out.goal_samples == 0) return finish("no_goal_sample");
  ss.setGoal(goals);

  ob::PlannerStatus solved = ss.solve(ob::timedPlannerTerminationCondition(secondsUntil(deadline)));
  if (solved != ob::PlannerStatus::EXACT_SOLUTION) return finish("not_solved");
  ss.simplifySolution(secondsUntil(deadline));
  const og::PathGeometric& path = ss.getSolutionPath();
  std::vector<ArmLengths> lengths;
  for (size_t i = 0; i < path.getStateCount(); ++i) lengths.push_back(lengthsOf(path.getState(i), problem.sections()));
  MotionClearance check = checkPath(lengths, problem.robot, obstacles, arm_radius);
  out.min_clearance = check.min_clearance;
  out.cost = pathCostOf(path, problem.robot, metric);
  out.waypoints = path.getStateCount();
  if (!check.clear) return finish("invalid_path");
  out.success = true;
  return finish("ok");
}

}  // namespace roadmap::bench
