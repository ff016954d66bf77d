#include "roadmap/api/trajectory_json.h"

#include <string>
#include <vector>

#include "request_fields.h"

namespace roadmap {

using nlohmann::json;

namespace {

constexpr double kMaxVelocity = 10.0;        // m/s: anything faster is a unit mistake
constexpr double kMaxAcceleration = 1000.0;  // m/s^2
constexpr double kMaxDt = 10.0;              // s
constexpr double kMaxTolerance = 0.01;       // m: a centimetre of actuator length is a quarter of its range
// The smallest limits that mean a motion (docs/spec.md 10.4): a micrometre per second, a micrometre per
// second squared, a nanometre of blend. Below them the timing's squared speeds underflow; no actuator
// is driven that slowly, and a blend under a nanometre is a stop at the corner (path_tolerance 0).
constexpr double kMinVelocity = 1e-6;      // m/s
constexpr double kMinAcceleration = 1e-6;  // m/s^2
constexpr double kMinTolerance = 1e-9;     // m, unless 0

double positiveNumber(const json& j, const std::string& path, double max) {
  double v = finiteNumber(j, path, 0.0, max);
  if (!(v > 0)) invalid(path + " must be > 0");
  return v;
}

double limitNumber(const json& j, const std::string& path, double min, double max) {
  double v = positiveNumber(j, path, max);
  if (v < min)
    invalid(path + " must lie in [" + json(min).dump() + ", " + json(max).dump() + "], got " + json(v).dump());
  return v;
}

[[noreturn]] void wrongCount(const std::string& path, int sections, size_t got) {
  invalid(path + " must be a number or an array of " + std::to_string(3 * sections) + " numbers (s1.l1 .. s" +
          std::to_string(sections) + ".l3), got an array of " + std::to_string(got));
}

// One number for all 3 n actuators of an arm of n sections, or an array of 3 n.
std::vector<double> perActuator(const json& j, const std::string& path, int sections, double min, double max) {
  if (!j.is_array()) return {limitNumber(j, path, min, max)};
  if (j.size() != 3 * static_cast<size_t>(sections)) wrongCount(path, sections, j.size());
  std::vector<double> v(j.size());
  for (size_t k = 0; k < v.size(); ++k) v[k] = limitNumber(j[k], path + "[" + std::to_string(k) + "]", min, max);
  return v;
}

// Built as the containers nlohmann wraps, reserved and moved in: pushing elements one by one into
// json values, and objects from initializer lists, made the DOM of a long trajectory three times slower
// to build and to dump (bench/json_bench.cpp).
json numbers(const ActuatorVector& v) {
  json::array_t a;
  a.reserve(v.size());
  for (int k = 0; k < v.size(); ++k) a.emplace_back(v[k]);
  return json(std::move(a));
}

json pointsJson(const std::vector<TrajectorySample>& samples) {
  json::array_t points;
  points.reserve(samples.size());
  for (const TrajectorySample& s : samples) {
    json::object_t p;
    p.emplace("t", s.t);
    p.emplace("lengths", numbers(s.lengths));
    p.emplace("velocities", numbers(s.velocities));
    p.emplace("accelerations", numbers(s.accelerations));
    points.emplace_back(std::move(p));
  }
  return json(std::move(points));
}

}  // namespace

TrajectoryLimits parseTrajectoryOptions(const json& j, int sections) {
  const std::string p = "options.trajectory";
  expectObject(j, p, {"max_velocity", "max_acceleration", "dt", "path_tolerance"});
  TrajectoryLimits l;
  l.max_velocity =
      perActuator(requireField(j, p, "max_velocity"), p + ".max_velocity", sections, kMinVelocity, kMaxVelocity);
  l.max_acceleration = perActuator(requireField(j, p, "max_acceleration"), p + ".max_acceleration", sections,
                                   kMinAcceleration, kMaxAcceleration);
  if (const json* dt = field(j, "dt")) l.dt = positiveNumber(*dt, p + ".dt", kMaxDt);
  if (const json* e = field(j, "path_tolerance")) {
    l.path_tolerance = finiteNumber(*e, p + ".path_tolerance", 0.0, kMaxTolerance);
    if (l.path_tolerance > 0 && l.path_tolerance < kMinTolerance)
      invalid(p + ".path_tolerance must be 0 or lie in [" + json(kMinTolerance).dump() + ", " +
              json(kMaxTolerance).dump() + "], got " + json(l.path_tolerance).dump());
  }
  return l;
}

json trajectoryJointNames(int sections) {
  json names = json::array();
  for (int s = 1; s <= sections; ++s)
    for (int l = 1; l <= 3; ++l) names.push_back("s" + std::to_string(s) + ".l" + std::to_string(l));
  return names;
}

namespace {

[[noreturn]] void tooManyPoints(const TrajectoryLimits& limits, size_t count, double duration, size_t max_points,
                                bool at_least) {
  invalid(ErrorCode::TooManyPoints,
          "options.trajectory.dt " + json(limits.dt).dump() + " s gives " + std::string(at_least ? "at least " : "") +
              (count > 1e12 ? std::string("too many") : std::to_string(count)) + " points over the trajectory's " +
              (at_least ? "shortest possible " : "") + json(duration).dump() + " s, more than the limit of " +
              std::to_string(max_points) + ": raise dt");
}

[[noreturn]] void overBudget(size_t left, size_t limit, size_t count) {
  invalid(ErrorCode::TooManyPoints,
          "options.trajectory: this trajectory's " + std::to_string(count) + " points do not fit the " +
              std::to_string(left) + " left of the batch's " + std::to_string(limit) +
              " trajectory points (--max-batch-points, all queries together): raise dt or split the batch");
}

}  // namespace

void throwRefusal(const TrajectoryRefusal& r) {
  switch (r.kind) {
    case TrajectoryRefusal::Kind::TooManyPoints:
      tooManyPoints(r.limits, r.points, r.duration, r.max_points, r.at_least);
    case TrajectoryRefusal::Kind::OverBudget:
      overBudget(r.budget_left, r.budget_limit, r.points);
    case TrajectoryRefusal::Kind::LimitsMismatch: {
      const size_t v = r.limits.max_velocity.size();
      if (v != 1 && v != static_cast<size_t>(r.actuators))
        wrongCount("options.trajectory.max_velocity", r.actuators / 3, v);
      wrongCount("options.trajectory.max_acceleration", r.actuators / 3, r.limits.max_acceleration.size());
    }
    case TrajectoryRefusal::Kind::DeadlineExceeded:
      break;
  }
  invalid(ErrorCode::DeadlineExceeded, "the trajectory's collision check exceeded the query's deadline");
}

json renderTrajectory(const TrajectoryOutcome& outcome) {
  if (outcome.refusal) throwRefusal(*outcome.refusal);
  return outcome.trajectory ? renderTrajectory(*outcome.trajectory) : json(nullptr);
}

json renderTrajectory(const ComputedTrajectory& t) {
  const PlannedMotion& m = t.planned;
  json out = {{"joint_names", trajectoryJointNames(m.motion.actuators() / 3)},
              {"dt", t.limits.dt},
              {"duration", m.motion.duration()},
              {"points", pointsJson(t.samples)},
              {"lower_bound_s", m.lower_bound},
              {"path_tolerance", t.limits.path_tolerance},
              {"corners_reduced", m.corners_reduced},
              {"clear", m.clearance.clear},
              {"min_clearance", nullptr},
              {"compute_ms", t.compute_ms}};
  if (std::isfinite(m.clearance.min_clearance)) out["min_clearance"] = m.clearance.min_clearance;
  return out;
}

json trajectoryJson(const std::vector<ArmLengths>& waypoints, const TrajectoryLimits& limits,
                    const ValidityChecker& validity, size_t max_points) {
  return renderTrajectory(computeTrajectory(waypoints, limits, validity, max_points));
}

}  // namespace roadmap
