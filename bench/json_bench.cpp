// roadmap-json-bench: the JSON share of a plan query: parsing a request and
// rendering its answer, on real answers of a full roadmap. Not part of the product.
//   roadmap-json-bench --data DIR [--cases N] [google benchmark flags, e.g. --benchmark_repetitions=5]
// The answer benchmarked is the median one (by waypoint count) of the first N obstacle-free
// bench cases that have a path; each benchmark renders it as the server does (endpoints::renderPlan, then
// dump), or parses the request body as the server does (parseRequestBody, parseQueryRequest).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>

#include "answer.h"
#include "cases.h"
#include "endpoints/endpoints.h"
#include "roadmap/api/engine.h"
#include "roadmap/api/request.h"
#include "roadmap/pipeline/refined_plan.h"
#include "roadmap/trajectory/trajectory.h"

using namespace roadmap;
using nlohmann::json;

namespace {

struct Fixture {
  std::shared_ptr<const Roadmap> rm;
  std::unique_ptr<Planner> planner;
  EngineLimits limits;
  std::string body, trajectory_body, obstacles_body;
  QueryRequest q, q_trajectory;
  PlanResult r;
  RefinedPath refined;
  size_t answer_bytes = 0;
};
Fixture* fx = nullptr;

json requestOf(const bench::BenchCase& c, bool trajectory, bool spheres) {
  json obstacles = json::array();
  if (spheres)
    for (const bench::SphereSpec& s : c.spheres)
      obstacles.push_back(
          {{"type", "sphere"}, {"center", {s.center[0], s.center[1], s.center[2]}}, {"radius", s.radius}});
  json options = {{"timeout_ms", 60000}};
  if (trajectory) options["trajectory"] = {{"max_velocity", 0.01}, {"max_acceleration", 0.05}};
  return {{"start", {{"id", c.start_id}}},
          {"goal", {{"point", {c.goal[0], c.goal[1], c.goal[2]}}}},
          {"obstacles", obstacles},
          {"options", options}};
}

PlanQuery planQueryOf(const QueryRequest& q) {
  PlanQuery pq;
  pq.start_id = q.start.id;
  pq.goal_point = q.goal;
  pq.options = q.options.plan;
  return pq;
}

// The parsed request as the plan endpoint renders it.
endpoints::PlanRequest parsedOf(const QueryRequest& q) {
  endpoints::PlanRequest p;
  p.request = q;
  p.query = roadmap::planQueryOf(p.request);
  p.options = answerOptionsOf(p.request, fx->limits);
  return p;
}

// Plans the first `count` cases and keeps the one of median waypoint count (refined, "cubes").
void setUp(const std::string& data, size_t count) {
  fx = new Fixture;
  fx->rm = Roadmap::openNewest(data, OpenOptions{});
  fx->planner = std::make_unique<Planner>(fx->rm, nullptr);
  std::vector<std::pair<size_t, bench::BenchCase>> solved;
  for (const bench::BenchCase& c : bench::drawCases(*fx->planner, count, false, 1)) {
    const QueryRequest q = parseQueryRequest(requestOf(c, false, false), *fx->rm, fx->limits);
    const PlanResult r = fx->planner->plan(planQueryOf(q));
    if (r.status == PlanStatus::Ok) solved.push_back({r.path.waypoints.size(), c});
  }
  if (solved.empty()) throw std::runtime_error("no case has a path");
  std::sort(solved.begin(), solved.end(), [](auto& a, auto& b) { return a.first < b.first; });
  const bench::BenchCase c = solved[solved.size() / 2].second;
  fx->body = requestOf(c, false, false).dump();
  fx->trajectory_body = requestOf(c, true, false).dump();
  const bench::BenchCase with_spheres = bench::drawCases(*fx->planner, 1, true, 1)[0];
  fx->obstacles_body = requestOf(with_spheres, false, true).dump();
  fx->q = parseQueryRequest(json::parse(fx->body), *fx->rm, fx->limits);
  fx->q_trajectory = parseQueryRequest(json::parse(fx->trajectory_body), *fx->rm, fx->limits);
  const PlanQuery pq = planQueryOf(fx->q);
  fx->r = fx->planner->plan(pq);
  fx->refined = refineAnswer(*fx->planner, pq, fx->r, RefineMode::Cubes, Deadline());
  std::fprintf(stderr, "median case: start %u goal %u, %zu waypoints (%zu refined), cost %.6f\n", c.start_id, c.goal_id,
               fx->r.path.waypoints.size(), fx->refined.waypoints.size(), fx->r.cost);
}

// As the server renders a body (server/query_server.cpp).
std::string render(const json& answer) { return answer.dump(-1, ' ', false, json::error_handler_t::replace); }

void BM_ParseRequest(benchmark::State& state, const std::string* body) {
  for (auto _ : state) {
    json j = parseRequestBody(*body, fx->limits.max_json_depth);
    QueryRequest q = parseQueryRequest(j, *fx->rm, fx->limits);
    benchmark::DoNotOptimize(q);
  }
  state.counters["bytes"] = static_cast<double>(body->size());
}

// refine: 0 the layered answer ("none"), 1 the refined one ("cubes"); the answer's JSON object, then its text.
void BM_RenderAnswer(benchmark::State& state, bool refine, bool backbone) {
  QueryRequest q = fx->q;
  q.options.include_backbone = backbone;
  const endpoints::PlanRequest p = parsedOf(q);
  const ValidityChecker validity = fx->planner->validityOf(p.query, Deadline());
  const PlanAnswer a = completePlanAnswer(fx->r, refine ? std::optional<RefinedPath>(fx->refined) : std::nullopt,
                                          validity, p.options, nullptr);
  size_t bytes = 0;
  for (auto _ : state) {
    std::string s = render(endpoints::renderPlan(a, p, *fx->rm));
    bytes = s.size();
    benchmark::DoNotOptimize(s);
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}

// With options.trajectory: the timed motion's computation is in it too (BM_TrajectoryMotion alone).
void BM_RenderAnswerWithTrajectory(benchmark::State& state) {
  const endpoints::PlanRequest p = parsedOf(fx->q_trajectory);
  const ValidityChecker validity = fx->planner->validityOf(p.query, Deadline());
  size_t bytes = 0;
  for (auto _ : state) {
    std::string s =
        render(endpoints::renderPlan(completePlanAnswer(fx->r, fx->refined, validity, p.options, nullptr), p, *fx->rm));
    bytes = s.size();
    benchmark::DoNotOptimize(s);
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}

void BM_TrajectoryMotion(benchmark::State& state) {
  const TrajectoryLimits& limits = *fx->q_trajectory.options.trajectory;
  for (auto _ : state) {
    const ObstacleList none;
    const ValidityChecker validity(fx->rm->robot(), fx->rm->record().disc, none, 0.0);
    PlannedMotion m = planMotion(fx->refined.waypoints, limits, validity);
    std::vector<TrajectorySample> samples = sampleMotion(m.motion, limits.dt, m.end);
    benchmark::DoNotOptimize(samples);
  }
}

// What a client does with the answer: parse its text.
void BM_ParseAnswer(benchmark::State& state) {
  const endpoints::PlanRequest p = parsedOf(fx->q);
  const ValidityChecker validity = fx->planner->validityOf(p.query, Deadline());
  const std::string text =
      render(endpoints::renderPlan(completePlanAnswer(fx->r, fx->refined, validity, p.options, nullptr), p, *fx->rm));
  for (auto _ : state) {
    json j = json::parse(text);
    benchmark::DoNotOptimize(j);
  }
  state.counters["bytes"] = static_cast<double>(text.size());
}

// The whole of one query as the server computes it, without HTTP: parse, plan, refine, render
// (one thread, so that the CPU time is all of it); and its parts, to see what lies outside them.
void BM_EngineQuery(benchmark::State& state) {
  const Engine engine(fx->rm, nullptr, fx->limits);
  for (auto _ : state) {
    std::string s = render(engine.plan(parseRequestBody(fx->body, fx->limits.max_json_depth)));
    benchmark::DoNotOptimize(s);
  }
}
void BM_PlannerOnly(benchmark::State& state) {
  const PlanQuery pq = planQueryOf(fx->q);
  for (auto _ : state) {
    PlanResult r = fx->planner->plan(pq);
    benchmark::DoNotOptimize(r);
  }
}
void BM_RefineOnly(benchmark::State& state) {
  const PlanQuery pq = planQueryOf(fx->q);
  for (auto _ : state) {
    RefinedPath p = refineAnswer(*fx->planner, pq, fx->r, RefineMode::Cubes, Deadline());
    benchmark::DoNotOptimize(p);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string data;
  size_t cases = 21;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--data") && i + 1 < argc)
      data = argv[++i];
    else if (!std::strcmp(argv[i], "--cases") && i + 1 < argc)
      cases = std::stoul(argv[++i]);
    else
      rest.push_back(argv[i]);
  }
  if (data.empty()) {
    std::fprintf(stderr, "usage: roadmap-json-bench --data DIR [--cases N] [--benchmark_...]\n");
    return 2;
  }
  setUp(data, cases);
  benchmark::RegisterBenchmark("parse_request/obstacle_free", BM_ParseRequest, &fx->body);
  benchmark::RegisterBenchmark("parse_request/three_spheres", BM_ParseRequest, &fx->obstacles_body);
  benchmark::RegisterBenchmark("parse_request/trajectory", BM_ParseRequest, &fx->trajectory_body);
  benchmark::RegisterBenchmark("render_answer/refine_none", BM_RenderAnswer, false, false);
  benchmark::RegisterBenchmark("render_answer/refine_cubes", BM_RenderAnswer, true, false);
  benchmark::RegisterBenchmark("render_answer/refine_cubes_backbone", BM_RenderAnswer, true, true);
  benchmark::RegisterBenchmark("render_answer/refine_cubes_trajectory", BM_RenderAnswerWithTrajectory);
  benchmark::RegisterBenchmark("trajectory_motion_only", BM_TrajectoryMotion);
  benchmark::RegisterBenchmark("client_parse_answer/refine_cubes", BM_ParseAnswer);
  benchmark::RegisterBenchmark("query/engine_plan_whole", BM_EngineQuery)->Unit(benchmark::kMillisecond)->Iterations(5);
  benchmark::RegisterBenchmark("query/planner_plan_only", BM_PlannerOnly)->Unit(benchmark::kMillisecond)->Iterations(5);
  benchmark::RegisterBenchmark("query/refine_cubes_only", BM_RefineOnly)->Unit(benchmark::kMillisecond)->Iterations(5);
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
