// options.trajectory parsing and the answer's trajectory field.
#include <gtest/gtest.h>

#include "roadmap/api/error.h"
#include "roadmap/api/trajectory_json.h"

using namespace roadmap;
using nlohmann::json;

namespace {

// The error a request's options.trajectory raises, or none.
std::optional<RequestError> errorOf(const json& j) {
  try {
    parseTrajectoryOptions(j);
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
       {"max_acceleration", json(std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9})}});
  EXPECT_EQ(l.max_velocity, ActuatorVector::Constant(0.02));
  EXPECT_EQ(l.max_acceleration[0], 0.1);
  EXPECT_EQ(l.max_acceleration[8], 0.9);
  EXPECT_EQ(l.dt, 0.01);  // defaults
  EXPECT_EQ(l.path_tolerance, 0.0005);
  l = parseTrajectoryOptions({{"max_velocity", 0.02}, {"max_acceleration", 0.1}, {"dt", 0.05}, {"path_tolerance", 0}});
  EXPECT_EQ(l.dt, 0.05);
  EXPECT_EQ(l.path_tolerance, 0.0);
}

TEST(TrajectoryOptions, TooManyPointsIsAnErrorNamingDt) {
  const std::vector<ArmLengths> w = {ArmLengths{}, ArmLengths{{{0.02, 0}, {0, 0}, {0, 0}}}};
  TrajectoryLimits l = parseTrajectoryOptions({{"max_velocity", 0.01}, {"max_acceleration", 0.05}, {"dt", 0.01}});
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
