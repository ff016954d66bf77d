// options.trajectory parsing and the answer's trajectory field.
#include <gtest/gtest.h>

#include "roadmap/api/error.h"
#include "roadmap/api/trajectory_json.h"

using namespace roadmap;
using nlohmann::json;

namespace {

// The error a request's options.trajectory raises for an arm of `sections` sections, or none.
std::optional<RequestError> errorOf(const json& j, int sections = 3) {
  try {
    parseTrajectoryOptions(j, sections);
  } catch (const RequestError& e) {
    return e;
  }
  return std::nullopt;
}

}  // namespace

TEST(TrajectoryOptions, BadLimitsAreErrorsNamingTheField) {
  const json ok = {{"max_velocity", 0.01}, {"max_acceleration", 0.05}};
  struct Bad {
    json patch;
    std::string field, code;
  };
  const std::vector<Bad> bad = {
      {{{"max_velocity", 0}}, "options.trajectory.max_velocity", "invalid_field"},
      {{{"max_velocity", -0.01}}, "options.trajectory.max_velocity", "invalid_field"},
      {{{"max_velocity", "fast"}}, "options.trajectory.max_velocity", "invalid_field"},
      {{{"max_velocity", json::array({0.01, 0.01})}}, "options.trajectory.max_velocity", "invalid_field"},
      {{{"max_velocity", json(std::vector<double>(10, 0.01))}}, "options.trajectory.max_velocity", "invalid_field"},
      {{{"max_velocity", json({0.01, 0.01, 0.01, 0.01, -1.0, 0.01, 0.01, 0.01, 0.01})}},
       "options.trajectory.max_velocity[4]",
       "invalid_field"},
      {{{"max_velocity", 1e9}}, "options.trajectory.max_velocity", "invalid_field"},
      {{{"max_acceleration", 0.0}}, "options.trajectory.max_acceleration", "invalid_field"},
      {{{"max_acceleration", json(std::vector<double>(8, 0.05))}},
       "options.trajectory.max_acceleration",
       "invalid_field"},
      {{{"max_acceleration", nullptr}}, "options.trajectory.max_acceleration", "invalid_field"},
      {{{"dt", 0}}, "options.trajectory.dt", "invalid_field"},
      {{{"dt", -0.01}}, "options.trajectory.dt", "invalid_field"},
      {{{"dt", 100}}, "options.trajectory.dt", "invalid_field"},
      {{{"path_tolerance", -0.001}}, "options.trajectory.path_tolerance", "invalid_field"},
      {{{"path_tolerance", 1.0}}, "options.trajectory.path_tolerance", "invalid_field"},
      {{{"jerk", 1.0}}, "options.trajectory.jerk", "unknown_field"},
  };
  for (const Bad& b : bad) {
    json j = ok;
    j.update(b.patch);
    std::optional<RequestError> e = errorOf(j);
    ASSERT_TRUE(e) << j.dump();
    EXPECT_EQ(errorCodeName(e->code), b.code) << j.dump();
    EXPECT_NE(std::string(e->what()).find(b.field), std::string::npos) << e->what();
  }
  for (const char* missing : {"max_velocity", "max_acceleration"}) {
    json j = ok;
    j.erase(missing);
    std::optional<RequestError> e = errorOf(j);
    ASSERT_TRUE(e);
    EXPECT_EQ(errorCodeName(e->code), std::string("missing_field"));
    EXPECT_NE(std::string(e->what()).find(std::string("options.trajectory.") + missing), std::string::npos);
  }
  std::optional<RequestError> e = errorOf(json::array());
  ASSERT_TRUE(e);
  EXPECT_EQ(errorCodeName(e->code), std::string("invalid_field"));
}

TEST(TrajectoryOptions, OneValueOrNine) {
  TrajectoryLimits l = parseTrajectoryOptions(
      {{"max_velocity", 0.02},
       {"max_acceleration", json(std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9})}},
      3);
  EXPECT_EQ(l.max_velocity, std::vector<double>{0.02});
  EXPECT_EQ(l.velocity(8), 0.02);
  EXPECT_EQ(l.acceleration(0), 0.1);
  EXPECT_EQ(l.acceleration(8), 0.9);
  EXPECT_EQ(l.dt, 0.01);  // defaults
  EXPECT_EQ(l.path_tolerance, 0.0005);
  l = parseTrajectoryOptions({{"max_velocity", 0.02}, {"max_acceleration", 0.1}, {"dt", 0.05}, {"path_tolerance", 0}},
                             3);
  EXPECT_EQ(l.dt, 0.05);
  EXPECT_EQ(l.path_tolerance, 0.0);
}

TEST(TrajectoryOptions, TooManyPointsIsAnErrorNamingDt) {
  const std::vector<ArmLengths> w = {ArmLengths(3, SectionLengths{0, 0}),
                                     ArmLengths{SectionLengths{0.02, 0}, {0, 0}, {0, 0}}};
  TrajectoryLimits l = parseTrajectoryOptions({{"max_velocity", 0.01}, {"max_acceleration", 0.05}, {"dt", 0.01}}, 3);
  // 0.02 at 0.01 m/s takes more than 2 s: over 200 points at 100 Hz.
  const RobotDescription robot;
  const ObstacleList none;
  const ValidityChecker validity(robot, Discretization{}, none, 0.0);
  try {
    trajectoryJson(w, l, validity, 150);
    FAIL() << "no error";
  } catch (const RequestError& e) {
    EXPECT_EQ(e.code, ErrorCode::TooManyPoints);
    EXPECT_NE(std::string(e.what()).find("options.trajectory.dt"), std::string::npos);
  }
  json t = trajectoryJson(w, l, validity, 1000);
  EXPECT_EQ(t["joint_names"].size(), 9u);
  EXPECT_EQ(t["joint_names"][0], "s1.l1");
  EXPECT_EQ(t["joint_names"][8], "s3.l3");
  EXPECT_GT(t["points"].size(), 200u);
  EXPECT_EQ(t["points"].back()["t"], t["duration"]);
  EXPECT_TRUE(t["min_clearance"].is_null());
}

namespace {

RobotDescription armOf(const std::vector<double>& backbone) {
  RobotDescription robot;
  robot.sections = PerSection<SectionGeometry>(static_cast<int>(backbone.size()));
  for (size_t i = 0; i < backbone.size(); ++i) robot.sections[static_cast<int>(i)].L = backbone[i];
  return robot;
}

}  // namespace

TEST(TrajectoryOptions, LimitArraysHoldThreeNumbersPerSectionOfTheArm) {
  for (int n : {1, 2, 4, 5}) {
    const json ok = {{"max_velocity", json(std::vector<double>(3 * n, 0.01))}, {"max_acceleration", 0.05}};
    TrajectoryLimits l = parseTrajectoryOptions(ok, n);
    EXPECT_EQ(l.max_velocity.size(), static_cast<size_t>(3 * n));
    EXPECT_TRUE(l.fits(3 * n));
    for (int count : {3 * n - 1, 3 * n + 1, 9}) {  // 9: the three-section arm's
      json bad = ok;
      bad["max_acceleration"] = std::vector<double>(static_cast<size_t>(count), 0.05);
      std::optional<RequestError> e = errorOf(bad, n);
      ASSERT_TRUE(e) << n << " sections, " << count << " values";
      EXPECT_EQ(errorCodeName(e->code), std::string("invalid_field"));
      const std::string expected = "options.trajectory.max_acceleration must be a number or an array of " +
                                   std::to_string(3 * n) + " numbers (s1.l1 .. s" + std::to_string(n) +
                                   ".l3), got an array of " + std::to_string(count);
      EXPECT_EQ(e->what(), expected);
    }
  }
}

TEST(TrajectoryOptions, TwoSectionArmAnswersSixActuators) {
  const RobotDescription robot = armOf({0.12, 0.18});
  Discretization disc;
  disc.sections = PerSection<SectionSampling>(2);
  const ObstacleList none;
  const ValidityChecker validity(robot, disc, none, 0.0);
  const std::vector<ArmLengths> w = {ArmLengths(2, SectionLengths{0, 0}),
                                     ArmLengths{SectionLengths{0.01, -0.004}, {0, 0.006}}};
  TrajectoryLimits l = parseTrajectoryOptions(
      {{"max_velocity", json({0.01, 0.01, 0.01, 0.005, 0.005, 0.005})}, {"max_acceleration", 0.05}, {"dt", 0.05}}, 2);
  json t = trajectoryJson(w, l, validity, 1000);
  EXPECT_EQ(t["joint_names"], json({"s1.l1", "s1.l2", "s1.l3", "s2.l1", "s2.l2", "s2.l3"}));
  for (const json& p : t["points"]) {
    ASSERT_EQ(p["lengths"].size(), 6u);
    ASSERT_EQ(p["velocities"].size(), 6u);
    ASSERT_EQ(p["accelerations"].size(), 6u);
    for (int j = 3; j < 6; ++j) ASSERT_LE(std::abs(p["velocities"][j].get<double>()), 0.005 * (1 + 1e-9));
  }
  EXPECT_EQ(t["points"].back()["lengths"], json({0.01, -0.004, -0.006, 0.0, 0.006, -0.006}));
  // s2.l3 moves 0.006 at most 0.005 m/s: over 1.2 s.
  EXPECT_GT(t["duration"].get<double>(), 1.2);
  // Limits read for another arm: refused naming the field, not computed.
  l.max_velocity.assign(9, 0.01);
  try {
    trajectoryJson(w, l, validity, 1000);
    FAIL() << "no error";
  } catch (const RequestError& e) {
    EXPECT_EQ(e.code, ErrorCode::InvalidField);
    EXPECT_EQ(std::string(e.what()),
              "options.trajectory.max_velocity must be a number or an array of 6 numbers (s1.l1 .. s2.l3), got an "
              "array of 9");
  }
}
