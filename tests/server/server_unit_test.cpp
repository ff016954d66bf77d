// Server pieces without sockets: Prometheus metrics, the route table and its robot prefix, the status table.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "roadmap/server/http_status.h"
#include "roadmap/server/metrics.h"
#include "roadmap/server/robot_registry.h"
#include "roadmap/server/routes.h"
#include "test_support.h"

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
  for (const char* line : {"roadmap_requests_total{route=\"/v1/plan\",status=\"200\"} 2",
                           "roadmap_requests_total{route=\"/v1/plan\",status=\"400\"} 1",
                           "roadmap_requests_total{route=\"/v1/fk\",status=\"200\"} 1",
                           "roadmap_request_duration_seconds_bucket{route=\"/v1/plan\",le=\"0.001\"} 0",
                           "roadmap_request_duration_seconds_bucket{route=\"/v1/plan\",le=\"0.005\"} 1",
                           "roadmap_request_duration_seconds_bucket{route=\"/v1/plan\",le=\"0.25\"} 2",
                           "roadmap_request_duration_seconds_bucket{route=\"/v1/plan\",le=\"30\"} 2",
                           "roadmap_request_duration_seconds_bucket{route=\"/v1/plan\",le=\"+Inf\"} 3",
                           "roadmap_request_duration_seconds_count{route=\"/v1/plan\"} 3",
                           "roadmap_request_duration_seconds_sum{route=\"/v1/plan\"} 100.203",
                           "roadmap_request_duration_seconds_bucket{route=\"/v1/fk\",le=\"0.001\"} 1",
                           "roadmap_queries_in_flight 3", "roadmap_info{roadmap=\"rm-1\"} 1"})
    EXPECT_TRUE(has(t, line)) << line << "\n" << t;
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
  EXPECT_TRUE(
      has(t, "roadmap_robot_request_duration_seconds_bucket{robot=\"arm-b\",route=\"/v1/plan\",le=\"0.25\"} 2"));
  EXPECT_TRUE(has(t, "roadmap_robot_request_duration_seconds_count{robot=\"arm-a\",route=\"/v1/plan\"} 1"));
  EXPECT_EQ(t.find("route=\"/v1/robots\",status"), t.rfind("route=\"/v1/robots\",status")) << "counted once";
  RobotStatus a{"arm-a", true, true, true, false, "", RoadmapRecord{}, ""};
  a.roadmap->id = "rm-a";
  RobotStatus b{"arm-b", false, false, false, false, "roadmap rm-b cannot be mapped", std::nullopt, ""};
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
  EXPECT_EQ(matchRoute("/v1/robots/a/metrics").route, nullptr);  // server-wide only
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
  EXPECT_EQ(httpStatus(ErrorCode::Unauthorized), 401);
  EXPECT_EQ(httpStatus(ErrorCode::Forbidden), 403);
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

// Two robots of different section lengths in one small store.
std::string twoRobotStore(const std::string& name) {
  const std::string store = roadmap::testing::scratchDir(name);
  for (const auto& [robot, length] : {std::pair<const char*, double>{"arm-a", 0.15}, {"arm-b", 0.11}}) {
    BuildOptions opt;
    opt.store_dir = store;
    opt.robot_name = robot;
    const double L = length;  // a structured binding cannot be captured (C++17)
    eachSection(opt.robot, [&](SectionGeometry& s) { s.L = L; });
    setSamples(opt.disc, 6);
    opt.disc.cube_size = 0.05;
    opt.threads = 1;
    buildRoadmap(opt);
  }
  return store;
}

ErrorCode codeOf(RobotRegistry& registry, const std::string& name, std::string* message = nullptr) {
  try {
    registry.engine(name);
  } catch (const RequestError& e) {
    if (message) *message = e.what();
    return e.code;
  }
  return ErrorCode::Internal;  // no error
}

TEST(RobotRegistry, MapsEachRobotOnceOnFirstUseWhateverTheConcurrentCallers) {
  const std::string store = twoRobotStore("registry");
  ThreadPool pool(1);
  RobotRegistry registry(store, {}, &pool, {});
  EXPECT_EQ(codeOf(registry, ""), ErrorCode::NotReady);  // the catalog not read yet
  registry.refresh();
  EXPECT_EQ(registry.defaultRobot(), "arm-a");  // the store's first robot
  std::vector<RobotStatus> all = registry.statuses();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].name, "arm-a");
  EXPECT_EQ(all[1].name, "arm-b");
  for (const RobotStatus& r : all) EXPECT_TRUE(r.ready && !r.mapped && r.roadmap) << r.name;

  std::vector<std::shared_ptr<const Engine>> got(8);
  std::vector<std::thread> callers;
  for (size_t i = 0; i < got.size(); ++i) callers.emplace_back([&, i] { got[i] = registry.engine("arm-b"); });
  for (std::thread& t : callers) t.join();
  for (const auto& e : got) EXPECT_EQ(e, got[0]);  // one mapping, shared
  EXPECT_DOUBLE_EQ(got[0]->roadmap().robot().sections[0].L, 0.11);
  EXPECT_TRUE(registry.status("arm-b")->mapped);
  EXPECT_FALSE(registry.status("arm-a")->mapped);
  EXPECT_DOUBLE_EQ(registry.engine("")->roadmap().robot().sections[0].L, 0.15);  // "" is the default robot

  std::string message;
  EXPECT_EQ(codeOf(registry, "arm-c", &message), ErrorCode::RobotNotFound);
  EXPECT_NE(message.find("arm-c"), std::string::npos) << message;
  EXPECT_EQ(codeOf(registry, "Arm<b>", &message), ErrorCode::RobotNotFound);
  EXPECT_EQ(message.find("Arm"), std::string::npos) << message;  // not a name: not echoed
}

TEST(RobotRegistry, ARobotThatCannotBeMappedIsUnreadyWhileTheOthersServe) {
  const std::string store = twoRobotStore("registry-damaged");
  ThreadPool pool(1);
  RobotRegistry registry(store, {}, &pool, {});
  registry.refresh();
  const RoadmapRecord b = *registry.status("arm-b")->roadmap;
  const std::string shard = store + "/" + b.directory + "/" + b.shards.at(0).file_name;
  {
    std::fstream f(shard, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(-2, std::ios::end);
    const char byte = static_cast<char>(f.get() ^ 0xff);  // the checksum no longer matches
    f.seekp(-2, std::ios::end);
    f.put(byte);
  }
  std::string message;
  EXPECT_EQ(codeOf(registry, "arm-b", &message), ErrorCode::RobotUnready);
  EXPECT_NE(message.find(b.shards.at(0).file_name), std::string::npos) << message;
  std::optional<RobotStatus> status = registry.status("arm-b");
  EXPECT_FALSE(status->ready);
  EXPECT_FALSE(status->mapped);
  EXPECT_EQ(status->reason, message.substr(message.find(": ") + 2)) << message;
  EXPECT_EQ(codeOf(registry, "arm-b"), ErrorCode::RobotUnready);  // remembered, not mapped again
  EXPECT_NE(registry.engine("arm-a"), nullptr);
}

}  // namespace
}  // namespace roadmap::server
