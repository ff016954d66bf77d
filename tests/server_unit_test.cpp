// Server pieces without sockets: Prometheus metrics, the route table, the status table.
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
  m.observe("/v1/plan", 200, 0.003);
  m.observe("/v1/plan", 200, 0.2);
  m.observe("/v1/plan", 400, 100.0);  // beyond the last bucket: only +Inf holds it
  m.observe("/v1/fk", 200, 0.001);    // on a bucket's bound: that bucket holds it (le)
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
  EXPECT_EQ(httpStatus(ErrorCode::DeadlineExceeded), 504);
  EXPECT_EQ(httpStatus(ErrorCode::Internal), 500);
}

}  // namespace
}  // namespace roadmap::server
