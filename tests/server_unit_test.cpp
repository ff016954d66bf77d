// Server pieces without sockets: Prometheus metrics, the route table and its robot prefix, the status table.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "roadmap_server/http_status.h"
#include "roadmap_server/metrics.h"
#include "roadmap_server/routes.h"

namespace roadmap::server {
namespace {

bool has(const std::string& text, const std::string& line) { return text.find(line + "\n") != std::string::npos; }

TEST(Metrics, CountersAndCumulativeHistogramBuckets) {
  Metrics m;
  m.observe("/v1/plan", "", 200, 0.003);
  m.observe("/v1/plan", "", 200, 0.2);
  m.observe("/v1/plan", "", 400, 100.0);  // beyond the last bucket: only +Inf holds it
  m.observe("/v1/fk", "", 200, 0.001);    // on a bucket's bound: that bucket holds it (le)
  std::string t = m.render("rm-1", 3);
  EXPECT_TRUE(has(t, "roadmap_requests_total{route=\"/v1/plan\",status=\"200\"} 2")) << t;
  EXPECT_TRUE(has(t, "roadmap_requests_total{route=\"/v1/plan\",status=\"400\"} 1"));
  EXPECT_TRUE(has(t, "roadmap_requests_total{route=\"/v1/fk\",status=\"200\"} 1"));
  EXPECT_TRUE(has(t, "roadmap_request_duration_seconds_bucket{route=\"/v1/plan\",le=\"0.001\"} 0"));
  EXPECT_TRUE(has(t, "roadmap_request_duration_seconds_bucket{route=\"/v1/plan\",le=\"0.005\"} 1"));
  EXPECT_TRUE(has(t, "roadmap_request_duration_seconds_bucket{route=\"/v1/plan\",le=\"0.25\"} 2"));
  EXPECT_TRUE(has(t, "roadmap_request_duration_seconds_bucket{route=\"/v1/plan\",le=\"30\"} 2"));
  EXPECT_TRUE(has(t, "roadmap_request_duration_seconds_bucket{route=\"/v1/plan\",le=\"+Inf\"} 3"));
  EXPECT_TRUE(has(t, "roadmap_request_duration_seconds_count{route=\"/v1/plan\"} 3"));
  EXPECT_TRUE(has(t, "roadmap_request_duration_seconds_sum{route=\"/v1/plan\"} 100.203"));
  EXPECT_TRUE(has(t, "roadmap_request_duration_seconds_bucket{route=\"/v1/fk\",le=\"0.001\"} 1"));
  EXPECT_TRUE(has(t, "roadmap_queries_in_flight 3"));
  EXPECT_TRUE(has(t, "roadmap_info{roadmap=\"rm-1\"} 1"));
}

TEST(Metrics, PerRobotSeriesBesideTheServerWideOnes) {
  Metrics m;
  m.observe("/v1/plan", "arm-a", 200, 0.003);
  m.observe("/v1/plan", "arm-b", 200, 0.2);
  m.observe("/v1/plan", "arm-b", 503, 0.001);
  m.observe("/v1/robots", "", 200, 0.001);
  std::string t = m.render("rm-1", 0);
  EXPECT_TRUE(has(t, "roadmap_requests_total{route=\"/v1/plan\",status=\"200\"} 2")) << t;
  EXPECT_TRUE(has(t, "roadmap_robot_requests_total{robot=\"arm-a\",route=\"/v1/plan\",status=\"200\"} 1"));
  EXPECT_TRUE(has(t, "roadmap_robot_requests_total{robot=\"arm-b\",route=\"/v1/plan\",status=\"200\"} 1"));
  EXPECT_TRUE(has(t, "roadmap_robot_requests_total{robot=\"arm-b\",route=\"/v1/plan\",status=\"503\"} 1"));
  EXPECT_TRUE(has(t, "roadmap_robot_request_duration_seconds_bucket{robot=\"arm-b\",route=\"/v1/plan\",le=\"0.25\"} 2"));
  EXPECT_TRUE(has(t, "roadmap_robot_request_duration_seconds_count{robot=\"arm-a\",route=\"/v1/plan\"} 1"));
  EXPECT_EQ(t.find("route=\"/v1/robots\",status"), t.rfind("route=\"/v1/robots\",status")) << "counted once";
  RobotStatus a{"arm-a", true, true, true, false, "", RoadmapRecord{}};
  a.roadmap->id = "rm-a";
  RobotStatus b{"arm-b", false, false, false, false, "roadmap rm-b cannot be mapped", std::nullopt};
  std::string g = Metrics::renderRobots({a, b});
  EXPECT_TRUE(has(g, "roadmap_robot_ready{robot=\"arm-a\"} 1")) << g;
  EXPECT_TRUE(has(g, "roadmap_robot_ready{robot=\"arm-b\"} 0"));
  EXPECT_TRUE(has(g, "roadmap_robot_mapped{robot=\"arm-b\"} 0"));
  EXPECT_TRUE(has(g, "roadmap_robot_info{robot=\"arm-a\",roadmap=\"rm-a\"} 1"));
  EXPECT_EQ(g.find("roadmap_robot_info{robot=\"arm-b\""), std::string::npos);
}

TEST(Routes, RobotPrefixServesEveryPerRobotRoute) {
  for (const Route& r : routes()) {
    const std::string path = r.path;
    if (path.compare(0, 4, "/v1/") != 0) continue;
    RouteMatch m = matchRoute("/v1/robots/arm_2-b" + path.substr(3));
    if (!r.per_robot) {
      EXPECT_EQ(m.route, nullptr) << path;
      continue;
    }
    EXPECT_EQ(m.route, &r) << path;
    EXPECT_TRUE(m.prefixed);
    EXPECT_EQ(m.robot, "arm_2-b");
    RouteMatch plain = matchRoute(path);
    EXPECT_EQ(plain.route, &r);
    EXPECT_FALSE(plain.prefixed);
  }
  EXPECT_EQ(matchRoute("/v1/robots").route, findRoute("/v1/robots"));
  EXPECT_FALSE(findRoute("/v1/robots")->per_robot);
  EXPECT_EQ(matchRoute("/v1/robots/a/metrics").route, nullptr);   // server-wide only
  EXPECT_EQ(matchRoute("/v1/robots/a/robots").route, nullptr);
  EXPECT_EQ(matchRoute("/v1/robots/a").route, nullptr);
  EXPECT_EQ(matchRoute("/v1/robots/a/").route, nullptr);
  EXPECT_EQ(matchRoute("/v1/robots/a/plan/").route, nullptr);
  EXPECT_EQ(matchRoute("/v1/robots/a/v1/plan").route, nullptr);
  EXPECT_EQ(matchRoute("/v1/robots/a/robots/b/plan").route, nullptr);
  RouteMatch empty = matchRoute("/v1/robots//plan");  // a route, for a name no robot has
  EXPECT_TRUE(empty.prefixed);
  EXPECT_EQ(empty.robot, "");
}

TEST(Routes, RobotNames) {
  EXPECT_TRUE(validRobotName("default"));
  EXPECT_TRUE(validRobotName("a"));
  EXPECT_TRUE(validRobotName("arm_2-b"));
  EXPECT_TRUE(validRobotName(std::string(64, 'z')));
  EXPECT_FALSE(validRobotName(std::string(65, 'z')));
  EXPECT_FALSE(validRobotName(""));
  for (const char* bad : {"Arm", "a b", "a.b", "a/b", "..", "\xc3\xa9", "a\n", "%41"})
    EXPECT_FALSE(validRobotName(bad)) << bad;
}

TEST(Routes, OneTableForPathsMethodsAndToolNames) {
  ASSERT_NE(findRoute("/v1/plan"), nullptr);
  EXPECT_EQ(findRoute("/v1/plan")->method, Method::Post);
  EXPECT_EQ(findRoute("/v1/health")->method, Method::Get);
  EXPECT_EQ(findRoute("/v1/planx"), nullptr);
  EXPECT_EQ(findRoute("/v1/plan/"), nullptr);
  EXPECT_EQ(findToolRoute("plan"), findRoute("/v1/plan"));
  EXPECT_EQ(findToolRoute("roadmap"), findRoute("/v1/roadmap"));
  EXPECT_EQ(findToolRoute("batch"), findRoute("/v1/plan/batch"));
  EXPECT_EQ(findToolRoute("health"), nullptr);  // answered by the server, not the engine
  ASSERT_NE(findRoute("/"), nullptr);           // the viewer; its other files are the server's to find
  EXPECT_EQ(findRoute("/")->responder, Responder::Static);
  EXPECT_EQ(findRoute("/index.html"), nullptr);
  std::set<std::string> paths;
  for (const Route& r : routes()) {
    EXPECT_TRUE(paths.insert(r.path).second) << r.path;
    EXPECT_EQ(r.responder == Responder::Engine, r.call != nullptr) << r.path;
    EXPECT_EQ(r.call != nullptr || r.responder == Responder::Batch, r.tool_name != nullptr) << r.path;
  }
  EXPECT_EQ(toolNames(), "roadmap, fk, plan, ik, reach, batch");
}

TEST(HttpStatus, ClientErrorsAre4xxAndTheRestAsDocumented) {
  EXPECT_EQ(httpStatus(ErrorCode::InvalidField), 400);
  EXPECT_EQ(httpStatus(ErrorCode::MalformedJson), 400);
  EXPECT_EQ(httpStatus(ErrorCode::NotFound), 404);
  EXPECT_EQ(httpStatus(ErrorCode::MethodNotAllowed), 405);
  EXPECT_EQ(httpStatus(ErrorCode::LengthRequired), 411);
  EXPECT_EQ(httpStatus(ErrorCode::PayloadTooLarge), 413);
  EXPECT_EQ(httpStatus(ErrorCode::UnsupportedContentEncoding), 415);
  EXPECT_EQ(httpStatus(ErrorCode::UnknownConfiguration), 422);
  EXPECT_EQ(httpStatus(ErrorCode::StartConfigurationRequired), 422);
  EXPECT_EQ(httpStatus(ErrorCode::NotReady), 503);
  EXPECT_EQ(httpStatus(ErrorCode::RobotNotFound), 404);
  EXPECT_EQ(httpStatus(ErrorCode::RobotUnready), 503);
  EXPECT_EQ(httpStatus(ErrorCode::DeadlineExceeded), 504);
  EXPECT_EQ(httpStatus(ErrorCode::Internal), 500);
}

}  // namespace
}  // namespace roadmap::server
