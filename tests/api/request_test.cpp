// The request parser of the api layer: every field, every error code it raises.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <set>

#include "roadmap/api/engine.h"
#include "roadmap/api/request.h"
#include "roadmap/collision/obstacle_shapes.h"
#include "small_roadmap.h"

namespace roadmap {
namespace {

using nlohmann::json;

class RequestTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { roadmap_ = testing::smallRoadmap(6, 0.01).rm; }
  static void TearDownTestSuite() { roadmap_.reset(); }
  const Roadmap& rm() const { return *roadmap_; }

  // The code of the RequestError `f` throws; fails the test if it throws nothing.
  template <class F>
  ErrorCode codeOf(F&& f, std::string* message = nullptr) {
    try {
      f();
    } catch (const RequestError& e) {
      if (message) *message = e.what();
      return e.code;
    }
    ADD_FAILURE() << "no RequestError";
    return ErrorCode::Internal;
  }
  ErrorCode queryCode(const std::string& body, std::string* message = nullptr) {
    return codeOf([&] { parseQueryRequest(json::parse(body), rm(), limits_); }, message);
  }
  QueryRequest query(const std::string& body) { return parseQueryRequest(json::parse(body), rm(), limits_); }

  EngineLimits limits_;
  static std::shared_ptr<const Roadmap> roadmap_;
};
std::shared_ptr<const Roadmap> RequestTest::roadmap_;

TEST_F(RequestTest, BodyErrors) {
  EXPECT_EQ(codeOf([] { parseRequestBody("{\"start\": ", 32); }), ErrorCode::MalformedJson);
  EXPECT_EQ(codeOf([] { parseRequestBody("{\"a\": NaN}", 32); }), ErrorCode::MalformedJson);
  EXPECT_EQ(codeOf([] { parseRequestBody("[[[[1]]]]", 3); }), ErrorCode::NestingTooDeep);
  EXPECT_NO_THROW(parseRequestBody("{\"a\": [[1]]}", 3));
  EXPECT_EQ(codeOf([] { parseRequestBody("[1, 2]", 32); }), ErrorCode::InvalidField);
  EXPECT_EQ(parseRequestBody("{\"a\": 1}", 32)["a"], 1);
}

// Bodies two readers could read differently are refused, each with its own code.
TEST_F(RequestTest, AmbiguousBodiesAreRefused) {
  std::string message;
  EXPECT_EQ(codeOf([] { parseRequestBody(std::string("{\"a\": 1}\0junk", 13), 32); }, &message), ErrorCode::NulInBody);
  EXPECT_NE(message.find("byte 8"), std::string::npos) << message;
  EXPECT_EQ(codeOf([] { parseRequestBody("{\"a\": \"\xff\"}", 32); }, &message), ErrorCode::InvalidUtf8);
  EXPECT_EQ(message.find('\xff'), std::string::npos) << "the raw byte is echoed";
  EXPECT_EQ(codeOf([] { parseRequestBody("{\"a\": \"\xed\xa0\x80\"}", 32); }), ErrorCode::InvalidUtf8);  // surrogate
  EXPECT_EQ(codeOf([] { parseRequestBody("{\"a\": \"\xc0\xaf\"}", 32); }), ErrorCode::InvalidUtf8);      // overlong
  EXPECT_NO_THROW(parseRequestBody("{\"a\": \"\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80\"}", 32));
  EXPECT_EQ(codeOf([] { parseRequestBody(R"({"a": 1, "b": 2, "a": 3})", 32); }, &message), ErrorCode::DuplicateKey);
  EXPECT_NE(message.find("\"a\""), std::string::npos) << message;
  EXPECT_EQ(codeOf([] { parseRequestBody(R"({"o": [{"k": 1}, {"k": 1, "k": 2}]})", 32); }, &message),
            ErrorCode::DuplicateKey);
  EXPECT_NE(message.find("o[1]"), std::string::npos) << message;
  EXPECT_NO_THROW(parseRequestBody(R"({"o": [{"k": 1}, {"k": 2}], "p": {"k": 3}})", 32));
  for (const char* id : {"1.0", "1e2", "2E0", "-0.0"})
    EXPECT_EQ(queryCode(std::string(R"({"start": {"id": )") + id + R"(}, "goal": {"id": 2}})"), ErrorCode::InvalidField)
        << id;
}

TEST_F(RequestTest, ConfigurationsById) {
  QueryRequest q = query(R"({"start": {"id": 7}, "goal": {"id": 11}})");
  EXPECT_FALSE(q.start.is_point);
  EXPECT_EQ(q.start.id, 7u);
  EXPECT_FALSE(q.start.snap_distance);
  EXPECT_EQ(q.goal, rm().tip(11));  // a goal configuration stands for its tip
  const std::string last = std::to_string(rm().configurationCount() - 1);
  EXPECT_EQ(query(R"({"start": {"id": )" + last + R"(}, "goal": {"id": 0}})").start.id, rm().configurationCount() - 1);
  std::string message;
  EXPECT_EQ(queryCode(R"({"start": {"id": )" + std::to_string(rm().configurationCount()) + R"(}, "goal": {"id": 0}})",
                      &message),
            ErrorCode::UnknownConfiguration);
  EXPECT_NE(message.find("start.id"), std::string::npos) << message;
  EXPECT_EQ(queryCode(R"({"start": {"id": -1}, "goal": {"id": 0}})"), ErrorCode::InvalidField);
  EXPECT_EQ(queryCode(R"({"start": {"id": 1.5}, "goal": {"id": 0}})"), ErrorCode::InvalidField);
  EXPECT_EQ(queryCode(R"({"start": {"id": "1"}, "goal": {"id": 0}})"), ErrorCode::InvalidField);
  // An integer written as 3.0 is refused (a reader in another language may round it).
  EXPECT_EQ(queryCode(R"({"start": {"id": 3.0}, "goal": {"id": 0}})"), ErrorCode::InvalidField);
}

TEST_F(RequestTest, ConfigurationsByLengthsSnapToTheirSample) {
  for (uint32_t id : {0u, 5u, static_cast<uint32_t>(rm().configurationCount() / 2)}) {
    ArmLengths l = rm().lengths(id);
    json sections = json::array();
    for (int i = 0; i < 3; ++i)
      sections.push_back(i == 1 ? json{l[i][0], l[i][1], -(l[i][0] + l[i][1])} : json{l[i][0], l[i][1]});
    ConfigSpec c = parseConfig({{"lengths", sections}}, "start", true, rm());
    EXPECT_EQ(c.id, id);
    ASSERT_TRUE(c.snap_distance);
    EXPECT_EQ(*c.snap_distance, 0.0);
  }
  // 1 mm off l1 (so l3 = -(l1 + l2) moves 1 mm too): the same sample, sqrt(2) mm away.
  ArmLengths l = rm().lengths(5);
  json off = {{l[0][0] + 0.001, l[0][1]}, {l[1][0], l[1][1]}, {l[2][0], l[2][1]}};
  ConfigSpec c = parseConfig({{"lengths", off}}, "start", true, rm());
  EXPECT_EQ(c.id, 5u);
  EXPECT_NEAR(*c.snap_distance, std::sqrt(2.0) * 0.001, 1e-12);
  auto code = [&](const json& lengths) {
    return codeOf([&] { parseConfig({{"lengths", lengths}}, "s", true, rm()); });
  };
  EXPECT_EQ(code(json{{0, 0}, {0, 0}}), ErrorCode::InvalidField);
  EXPECT_EQ(code(json{{0, 0}, {0}, {0, 0}}), ErrorCode::InvalidField);
  EXPECT_EQ(code(json{{0, 0, 0.01}, {0, 0}, {0, 0}}), ErrorCode::ConfigurationNotOnRobot);
  EXPECT_EQ(code(json{{0.5, 0.5}, {0, 0}, {0, 0}}), ErrorCode::ConfigurationNotOnRobot);
  EXPECT_EQ(code(json{{2.0, 0}, {0, 0}, {0, 0}}), ErrorCode::InvalidField);  // beyond [-1, 1] m
}

TEST_F(RequestTest, ConfigurationsByPoint) {
  QueryRequest q = query(R"({"start": {"point": [0.1, -0.2, 0.3]}, "goal": {"point": [0, 0, 0.4]}})");
  EXPECT_TRUE(q.start.is_point);
  EXPECT_EQ(q.start.point, Eigen::Vector3d(0.1, -0.2, 0.3));
  EXPECT_EQ(q.goal, Eigen::Vector3d(0, 0, 0.4));
  EXPECT_EQ(queryCode(R"({"start": {"point": [0.1, 0.2]}, "goal": {"id": 0}})"), ErrorCode::InvalidField);
  EXPECT_EQ(queryCode(R"({"start": {"point": [0.1, 0.2, 2000]}, "goal": {"id": 0}})"), ErrorCode::InvalidField);
  EXPECT_EQ(queryCode(R"({"start": {"point": [0, 0, 0], "id": 1}, "goal": {"id": 0}})"), ErrorCode::InvalidField);
  EXPECT_EQ(queryCode(R"({"start": {}, "goal": {"id": 0}})"), ErrorCode::InvalidField);
  EXPECT_EQ(queryCode(R"({"start": {"pose": 1}, "goal": {"id": 0}})"), ErrorCode::UnknownField);
  EXPECT_EQ(queryCode(R"({"start": 3, "goal": {"id": 0}})"), ErrorCode::InvalidField);
}

TEST_F(RequestTest, TopLevelFields) {
  EXPECT_EQ(queryCode(R"({"goal": {"id": 0}})"), ErrorCode::MissingField);
  EXPECT_EQ(queryCode(R"({"start": {"id": 0}})"), ErrorCode::MissingField);
  std::string message;
  EXPECT_EQ(queryCode(R"({"start": {"id": 0}, "goal": {"id": 0}, "colour": 1})", &message), ErrorCode::UnknownField);
  EXPECT_EQ(message, "unknown field colour");
  QueryRequest q = query(R"({"start": {"id": 0}, "goal": {"id": 0}, "obstacles": null, "options": null})");
  EXPECT_TRUE(q.obstacles.empty());
  EXPECT_EQ(q.options.plan.timeout_ms, limits_.default_timeout_ms);
}

TEST_F(RequestTest, FkTakesNoPoint) {
  EXPECT_EQ(parseFkRequest(json::parse(R"({"config": {"id": 9}})"), rm()).id, 9u);
  std::string message;
  EXPECT_EQ(codeOf([&] { parseFkRequest(json::parse(R"({"config": {"point": [0, 0, 0]}})"), rm()); }, &message),
            ErrorCode::InvalidField);
  EXPECT_EQ(message, "config.point is not allowed here; give id or lengths");
  EXPECT_EQ(codeOf([&] { parseFkRequest(json::parse(R"({})"), rm()); }), ErrorCode::MissingField);
  EXPECT_EQ(codeOf([&] { parseFkRequest(json::parse(R"({"config": {"id": 1}, "x": 0})"), rm()); }),
            ErrorCode::UnknownField);
}

TEST_F(RequestTest, Obstacles) {
  const std::string head = R"({"start": {"id": 0}, "goal": {"id": 0}, "obstacles": )";
  QueryRequest q = query(head + R"([{"type": "sphere", "center": [0.1, 0.2, 0.3], "radius": 0.05}]})");
  ASSERT_EQ(q.obstacles.size(), 1u);
  // Through the interface: the surface is 0.05 from the centre.
  EXPECT_NEAR(q.obstacles[0]->distanceToPoint({0.1, 0.2, 0.5}), 0.15, 1e-15);
  EXPECT_NEAR(q.obstacles[0]->distanceToPoint({0.1, 0.2, 0.3}), -0.05, 1e-15);
  std::string message;
  EXPECT_EQ(queryCode(head + R"([{"type": "cylinder", "center": [0, 0, 0], "radius": 1}]})", &message),
            ErrorCode::InvalidField);
  EXPECT_EQ(message, "obstacles[0].type must be \"sphere\", \"box\", \"capsule\" or \"points\"");
  // A field of another kind is wrong for this one.
  EXPECT_EQ(queryCode(head + R"([{"type": "box", "center": [0, 0, 0], "radius": 1}]})", &message),
            ErrorCode::UnknownField);
  EXPECT_EQ(message, "unknown field obstacles[0].radius");
  EXPECT_EQ(queryCode(head + R"([{"type": "box", "center": [0, 0, 0], "half_extents": [1, 0, 1]}]})", &message),
            ErrorCode::InvalidField);
  EXPECT_EQ(message, "obstacles[0].half_extents[1] must be positive");
  q = query(head + R"([{"type": "points", "points": [], "radius": 0.01}]})");
  EXPECT_TRUE(q.obstacles.empty());  // an empty cloud avoids nothing
  EXPECT_EQ(queryCode(head + R"([{"type": "sphere", "center": [0, 0, 0], "radius": 0}]})"), ErrorCode::InvalidField);
  EXPECT_EQ(queryCode(head + R"([{"type": "sphere", "center": [0, 0], "radius": 1}]})"), ErrorCode::InvalidField);
  EXPECT_EQ(queryCode(head + R"([{"type": "sphere", "radius": 1}]})"), ErrorCode::MissingField);
  EXPECT_EQ(queryCode(head + R"([{"center": [0, 0, 0], "radius": 1}]})"), ErrorCode::MissingField);
  EXPECT_EQ(queryCode(head + R"([{"type": "sphere", "center": [0, 0, 0], "radius": 1, "colour": 2}]})"),
            ErrorCode::UnknownField);
  EXPECT_EQ(queryCode(head + R"({"type": "sphere"}})"), ErrorCode::InvalidField);
  EXPECT_EQ(queryCode(head + R"([3]})"), ErrorCode::InvalidField);
  json many = json::array();
  for (size_t k = 0; k <= limits_.max_obstacles; ++k)
    many.push_back({{"type", "sphere"}, {"center", {0, 0, 0}}, {"radius", 0.1}});
  EXPECT_EQ(queryCode(head + many.dump() + "}"), ErrorCode::TooManyObstacles);
  many.erase(many.begin());
  EXPECT_EQ(query(head + many.dump() + "}").obstacles.size(), limits_.max_obstacles);
}

// voxel_size keeps, per world-aligned voxel, the input point nearest its centre (the first on a tie),
// in input order: checked against a plain quadratic selection written here.
TEST_F(RequestTest, PointCloudVoxelSizeDownsamples) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  const double voxel = 0.05;
  json pts = json::array();
  std::vector<Eigen::Vector3d> input;
  for (int k = 0; k < 600; ++k) {
    // Every tenth point repeats an earlier one: exact ties keep the first.
    Eigen::Vector3d p = k % 10 == 9 ? input[rng() % input.size()] : Eigen::Vector3d(u(rng), u(rng), u(rng));
    input.push_back(p);
    pts.push_back({p.x(), p.y(), p.z()});
  }
  const std::string body =
      json{{"start", {{"id", 0}}},
           {"goal", {{"id", 0}}},
           {"obstacles", {{{"type", "points"}, {"points", pts}, {"radius", 0.01}, {"voxel_size", voxel}}}}}
          .dump();
  QueryRequest q = query(body);
  ASSERT_EQ(q.obstacles.size(), 1u);
  const auto& cloud = dynamic_cast<const PointCloud&>(*q.obstacles[0]);
  std::vector<Eigen::Vector3d> expected;
  for (size_t i = 0; i < input.size(); ++i) {
    auto cell = [&](const Eigen::Vector3d& p) {
      return std::array<long, 3>{long(std::floor(p.x() / voxel)), long(std::floor(p.y() / voxel)),
                                 long(std::floor(p.z() / voxel))};
    };
    const auto c = cell(input[i]);
    const Eigen::Vector3d centre = voxel * (Eigen::Vector3d(c[0], c[1], c[2]) + Eigen::Vector3d::Constant(0.5));
    bool kept = true;
    for (size_t j = 0; j < input.size() && kept; ++j) {
      if (j == i || cell(input[j]) != c) continue;
      const double dj = (input[j] - centre).squaredNorm(), di = (input[i] - centre).squaredNorm();
      if (dj < di || (dj == di && j < i)) kept = false;
    }
    if (kept) expected.push_back(input[i]);
  }
  ASSERT_LT(expected.size(), input.size());
  ASSERT_EQ(cloud.points().size(), expected.size());
  for (size_t k = 0; k < expected.size(); ++k) EXPECT_EQ(cloud.points()[k], expected[k]) << k;
  // Off by default and with null: the cloud as given, each repeated point read once (the first, in order).
  std::vector<Eigen::Vector3d> distinct;
  for (const Eigen::Vector3d& p : input)
    if (std::find(distinct.begin(), distinct.end(), p) == distinct.end()) distinct.push_back(p);
  ASSERT_LT(distinct.size(), input.size());
  json plain = json::parse(body);
  plain["obstacles"][0].erase("voxel_size");
  EXPECT_EQ(dynamic_cast<const PointCloud&>(*query(plain.dump()).obstacles[0]).points(), distinct);
  plain["obstacles"][0]["voxel_size"] = nullptr;
  EXPECT_EQ(dynamic_cast<const PointCloud&>(*query(plain.dump()).obstacles[0]).points(), distinct);
  // Limits and types.
  const std::string head =
      R"({"start": {"id": 0}, "goal": {"id": 0}, "obstacles": [{"type": "points", "points": [[0, 0, 0]], "radius": 0.01, "voxel_size": )";
  std::string message;
  EXPECT_EQ(queryCode(head + "0}]}", &message), ErrorCode::InvalidField);
  EXPECT_EQ(message, "obstacles[0].voxel_size must lie in [0.0001, 1.0], got 0.0");
  EXPECT_EQ(queryCode(head + "2}]}", &message), ErrorCode::InvalidField);
  EXPECT_EQ(message, "obstacles[0].voxel_size must lie in [0.0001, 1.0], got 2.0");
  EXPECT_EQ(queryCode(head + "\"5mm\"}]}", &message), ErrorCode::InvalidField);
  EXPECT_EQ(message, "obstacles[0].voxel_size must be a number, got string");
  EXPECT_EQ(
      queryCode(
          R"({"start": {"id": 0}, "goal": {"id": 0}, "obstacles": [{"type": "sphere", "center": [0, 0, 0], "radius": 0.1, "voxel_size": 0.01}]})",
          &message),
      ErrorCode::UnknownField);
  EXPECT_EQ(message, "unknown field obstacles[0].voxel_size");
}

// Point clouds come with their distance field over the roadmap's workspace, unless the limits say none.
TEST_F(RequestTest, PointCloudsBuildTheirField) {
  const std::string body =
      R"({"start": {"id": 0}, "goal": {"id": 0}, "obstacles": [{"type": "points", "points": [[0.1, 0.1, 0.1], [0.12, 0.1, 0.1]], "radius": 0.01}]})";
  const auto with = query(body);
  const auto* field = dynamic_cast<const PointCloud&>(*with.obstacles[0]).field();
  ASSERT_NE(field, nullptr);
  EXPECT_GE(field->voxelSize(), kFieldMinVoxel);
  EngineLimits none = limits_;
  none.field_max_bytes = 0;
  const auto without = parseQueryRequest(json::parse(body), rm(), none);
  EXPECT_EQ(dynamic_cast<const PointCloud&>(*without.obstacles[0]).field(), nullptr);
  EngineLimits fixed = limits_;
  fixed.field_voxel_size = 0.02;
  const auto chosen = parseQueryRequest(json::parse(body), rm(), fixed);
  EXPECT_EQ(dynamic_cast<const PointCloud&>(*chosen.obstacles[0]).field()->voxelSize(), 0.02);
}

TEST_F(RequestTest, Options) {
  const std::string head = R"({"start": {"id": 0}, "goal": {"id": 0}, "options": )";
  QueryRequest q = query(head + R"({"metric": "actuator", "max_step": 2, "arm_radius": 0.01, "timeout_ms": 1500,
                                     "include_backbone": true}})");
  EXPECT_EQ(q.options.plan.metric, Metric::Actuator);
  EXPECT_EQ(q.options.plan.max_step, 2);
  EXPECT_EQ(q.options.plan.arm_radius, 0.01);
  EXPECT_EQ(q.options.plan.timeout_ms, 1500);
  EXPECT_TRUE(q.options.include_backbone);
  q = query(head + R"({"metric": "angles", "max_step": null}})");
  EXPECT_EQ(q.options.plan.metric, Metric::Angles);
  EXPECT_FALSE(q.options.plan.max_step);
  EXPECT_FALSE(q.options.include_backbone);
  for (const char* bad : {R"({"metric": "euclid"})", R"({"metric": 1})", R"({"max_step": 128})", R"({"max_step": -1})",
                          R"({"max_step": 1.5})", R"({"arm_radius": -0.1})", R"({"arm_radius": 2})",
                          R"({"timeout_ms": 0})", R"({"timeout_ms": 60001})", R"({"include_backbone": 1})", "3"})
    EXPECT_EQ(queryCode(head + bad + "}"), ErrorCode::InvalidField) << bad;
  EXPECT_EQ(queryCode(head + R"({"refine_everything": true})" + "}"), ErrorCode::UnknownField);
  limits_.max_timeout_ms = 100;
  EXPECT_EQ(queryCode(head + R"({"timeout_ms": 101})" + "}"), ErrorCode::InvalidField);
  EXPECT_EQ(query(head + R"({"timeout_ms": 100})" + "}").options.plan.timeout_ms, 100);
}

TEST_F(RequestTest, EngineCodes) {
  Engine engine(roadmap_, nullptr, limits_);
  EXPECT_EQ(codeOf([&] { engine.ik(json::parse(R"({"start": {"point": [0, 0, 0.3]}, "goal": {"id": 0}})")); }),
            ErrorCode::StartConfigurationRequired);
  EXPECT_EQ(codeOf([&] {
              engine.plan(json::parse(R"({"start": {"id": 0}, "goal": {"id": 1}, "options": {"timeout_ms": 1e-9}})"));
            }),
            ErrorCode::DeadlineExceeded);
  EXPECT_EQ(engine.plan(json::parse(R"({"start": {"id": 0}, "goal": {"id": 1}})"))["status"], "ok");
}

TEST(ErrorCodes, NamesAreDistinctAndSnakeCase) {
  std::set<std::string> names;
  for (int c = 0; c <= static_cast<int>(ErrorCode::Internal); ++c) {
    std::string name = errorCodeName(static_cast<ErrorCode>(c));
    EXPECT_TRUE(names.insert(name).second) << name;
    for (char ch : name) EXPECT_TRUE((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_') << name;
  }
  EXPECT_EQ(errorBody(ErrorCode::InvalidField, "x").dump(), R"({"error":{"code":"invalid_field","message":"x"}})");
}

}  // namespace
}  // namespace roadmap
