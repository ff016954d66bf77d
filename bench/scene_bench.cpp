#include "scene_bench.h"

#include <cmath>
#include <ctime>

#include <chrono>
#include <cstdio>
#include <map>

#include "roadmap/api/request.h"
#include "roadmap/api/scene_store.h"
#include "roadmap/pipeline/portfolio_plan.h"
#include "roadmap/util/progress_bar.h"
#include "summary.h"

namespace roadmap::bench {

namespace {

using nlohmann::json;

constexpr const char* kSceneName = "bench-scene";

std::vector<BenchCase> drawSceneCases(const Planner& planner, const ObstacleList& obstacles, size_t count,
                                      uint64_t seed) {
  const Roadmap& rm = planner.roadmap();
  SplitMix64 rng(seed * 2 + 0x5CE7E);
  auto freeId = [&] {
    for (;;) {
      const auto id = static_cast<uint32_t>(rng.below(rm.configurationCount()));
      if (!planner.collides(id, obstacles, 0.0)) return id;
    }
  };
  std::vector<BenchCase> cases;
  while (cases.size() < count) {
    BenchCase c;
    c.start_id = freeId();
    c.goal_id = freeId();
    c.goal = rm.tip(c.goal_id);
    if (cubeOf(rm.tip(c.start_id), rm.cubeSize()) == cubeOf(c.goal, rm.cubeSize())) continue;
    cases.push_back(c);
  }
  return cases;
}

json planOnScene(const Engine& engine, const BenchCase& c, const std::string& mode, double timeout_ms) {
  json options = json::object();
  if (mode != "auto") options["refine"] = mode;
  if (timeout_ms > 0) options["timeout_ms"] = timeout_ms;
  const json request = {{"start", {{"id", c.start_id}}},
                        {"goal", {{"point", {c.goal[0], c.goal[1], c.goal[2]}}}},
                        {"scene", kSceneName},
                        {"options", options}};
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = processCpuSeconds();  // the planner's pool threads count too
  json answer;
  try {
    answer = engine.plan(request);
  } catch (const RequestError& e) {
    if (e.code != ErrorCode::DeadlineExceeded) throw;
    answer = {{"status", "timeout"}};  // the 504 a client would see
  }
  json rec = {{"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()},
              {"cpu_s", processCpuSeconds() - cpu0},
              {"status", answer["status"]}};
  if (answer["status"] == "ok") {
    rec["cost"] = answer["cost"];
    rec["optimal"] = answer["optimal"];
  }
  if (answer.contains("reason")) rec["reason"] = answer["reason"];
  if (answer.contains("stats"))
    for (const char* k : {"stage", "deadline_hit", "edges_checked", "edges_rejected", "relaxations", "refine_ms",
                          "roadmap_lower_bound", "roadmap_cost"})
      if (answer["stats"].contains(k)) rec[k] = answer["stats"][k];
  return rec;
}

// The default answer again, in process over the same obstacles: what each stage spent.
json profileCase(const Planner& planner, const BenchCase& c, const ObstacleList& obstacles, double timeout_ms) {
  PlanQuery q;
  q.start_id = c.start_id;
  q.goal_point = c.goal;
  q.obstacles = obstacles;
  q.options.timeout_ms = timeout_ms > 0 ? timeout_ms : 10000;
  const PortfolioAnswer a = planPortfolio(planner, q, Deadline::afterMs(q.options.timeout_ms));
  json stages = json::array();
  for (const PortfolioAnswer::StageTime& st : a.stage_times)
    stages.push_back({{"stage", stageName(st.stage)},
                      {"search_ms", st.search_ms},
                      {"refine_ms", st.refine_ms},
                      {"cost", std::isfinite(st.cost) ? json(st.cost) : json(nullptr)},
                      {"cost", std::isfinite(st.cost) ? json(st.cost) : json(nullptr)},
                      {"edges_checked", st.stats.edges_checked},
                      {"edges_rejected", st.stats.edges_rejected},
                      {"rounds", st.stats.rounds},
                      {"relaxations", st.stats.relaxations},
                      {"configs", st.stats.configs},
                      {"purged", st.stats.purged},
                      {"layers", st.stats.layers}});
  return {{"ms", a.ms},
          {"stage", stageName(a.stage)},
          {"lower_bound", a.lower_bound},
          {"cost", a.path.cost},
          {"stages", stages}};
}

json summarizeMode(const json& per_case, const std::string& mode, bool peer) {
  std::vector<double> wall, cpu, ratio;
  size_t ok = 0, no_path = 0, timeout = 0, deadline_hit = 0, both = 0, at_most = 0;
  std::map<std::string, size_t> stages;
  for (const json& rec : per_case) {
    const json& m = rec[mode];
    wall.push_back(m["wall_s"]);
    cpu.push_back(m["cpu_s"]);
    const std::string status = m["status"];
    ok += status == "ok";
    no_path += status == "no_path";
    timeout += status == "timeout";
    deadline_hit += m.value("deadline_hit", false);
    if (m.contains("stage")) ++stages[m["stage"].get<std::string>()];
    if (peer && status == "ok" && rec.contains("peer_cost")) {
      ++both;
      const double ours = m["cost"], theirs = rec["peer_cost"];
      at_most += ours <= theirs;
      if (ours > 0) ratio.push_back(theirs / ours);
    }
  }
  auto figures = [](const Summary& s) {
    return json{{"median_s", s.median}, {"p95_s", s.p95}, {"p99_s", s.p99}, {"max_s", s.max}, {"mean_s", s.mean}};
  };
  json out = {{"cases", per_case.size()},
              {"ok", ok},
              {"no_path", no_path},
              {"timeout", timeout},
              {"deadline_hit", deadline_hit},
              {"wall", figures(summarize(wall))},
              {"cpu", figures(summarize(cpu))},
              {"stages", stages}};
  if (peer)
    out["vs_ompl"] = {{"both_ok", both},
                      {"share_ours_at_most_ompl", both ? static_cast<double>(at_most) / both : 0.0},
                      {"median_ompl_cost_over_ours", summarize(ratio).median}};
  return out;
}

json summarizePeer(const json& per_case) {
  std::vector<double> wall;
  size_t ok = 0;
  for (const json& rec : per_case) {
    if (!rec.contains("peer_s")) continue;
    wall.push_back(rec["peer_s"]);
    ok += rec["peer_status"] == "ok";
  }
  const Summary s = summarize(wall);
  return {{"name", "ompl-rrtconnect+simplifier"},
          {"ok", ok},
          {"cases", wall.size()},
          {"wall", {{"median_s", s.median}, {"p95_s", s.p95}, {"p99_s", s.p99}, {"max_s", s.max}}}};
}

}  // namespace

json runSceneSet(const Planner& planner, std::shared_ptr<const Roadmap> roadmap, ThreadPool* pool,
                 const EngineLimits& limits, const json& body, const SceneBenchOptions& opt) {
  SceneLimits scene_limits;
  scene_limits.max_points = limits.max_points;
  auto scenes = std::make_shared<SceneStore>(scene_limits);
  const Engine engine(roadmap, pool, limits, scenes);
  const auto u0 = std::chrono::steady_clock::now();
  json upload = engine.putScene(kSceneName, body);
  upload["in_process_ms"] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - u0).count();
  // The scene's own prepared obstacles (a sensor's cloud included) for drawing the cases and for the peer.
  const std::shared_ptr<const Scene> stored = scenes->get(roadmap->record().robot_name, "", kSceneName);
  if (!stored) throw std::runtime_error("--scene: the uploaded scene is not in the store");
  const ObstacleList& list = stored->obstacles;
  const size_t points = stored->points;
  std::fprintf(stderr, "scene: %zu obstacles, %zu points, prepared in %.1f ms\n", list.size(), points,
               upload["in_process_ms"].get<double>());
  const std::vector<BenchCase> cases = drawSceneCases(planner, list, opt.cases, opt.seed);
  json per_case = json::array();
  ProgressBar bar;
  for (size_t i = opt.first_case; i < cases.size(); ++i) {
    const BenchCase& c = cases[i];
    json rec = {{"start_id", c.start_id}, {"goal_id", c.goal_id}, {"goal", {c.goal[0], c.goal[1], c.goal[2]}}};
    for (const char* mode : {"auto", "none"}) rec[mode] = planOnScene(engine, c, mode, opt.timeout_ms);
    if (opt.profile_ms > 0 && rec["auto"]["wall_s"].get<double>() * 1000 > opt.profile_ms)
      rec["profile"] = profileCase(planner, c, list, opt.timeout_ms);
    if (opt.peer) opt.peer(c, list, rec);
    per_case.push_back(rec);
    bar.update("scene", static_cast<double>(i + 1) / cases.size(),
               std::to_string(i + 1) + "/" + std::to_string(cases.size()));
  }
  json out = {{"obstacles", list.size()},
              {"cloud_points", points},
              {"upload", upload},
              {"cases_drawn",
               "start: a uniformly drawn roadmap configuration, drawn again until free; goal: the tip "
               "of another such configuration in another cube"}};
  for (const char* mode : {"auto", "none"}) out[mode] = summarizeMode(per_case, mode, static_cast<bool>(opt.peer));
  if (opt.peer) out["ompl"] = summarizePeer(per_case);
  out["per_case"] = per_case;
  for (const char* mode : {"auto", "none"}) {
    const json& s = out[mode];
    std::printf(
        "scene %-4s cases %zu ok %zu no_path %zu timeout %zu deadline_hit %zu  wall median %.4f s p95 %.4f s "
        "p99 %.4f s max %.4f s  cpu median %.4f s p95 %.4f s max %.4f s",
        mode, s["cases"].get<size_t>(), s["ok"].get<size_t>(), s["no_path"].get<size_t>(), s["timeout"].get<size_t>(),
        s["deadline_hit"].get<size_t>(), s["wall"]["median_s"].get<double>(), s["wall"]["p95_s"].get<double>(),
        s["wall"]["p99_s"].get<double>(), s["wall"]["max_s"].get<double>(), s["cpu"]["median_s"].get<double>(),
        s["cpu"]["p95_s"].get<double>(), s["cpu"]["max_s"].get<double>());
    if (s.contains("vs_ompl"))
      std::printf("  |  vs ompl: both ok %zu, ours <= ompl %.1f%%, ompl/ours median %.3f",
                  s["vs_ompl"]["both_ok"].get<size_t>(), 100 * s["vs_ompl"]["share_ours_at_most_ompl"].get<double>(),
                  s["vs_ompl"]["median_ompl_cost_over_ours"].get<double>());
    std::printf("  stages %s\n", s["stages"].dump().c_str());
  }
  if (opt.peer)
    std::printf("scene ompl ok %zu of %zu  wall median %.4f s p95 %.4f s max %.4f s\n", out["ompl"]["ok"].get<size_t>(),
                out["ompl"]["cases"].get<size_t>(), out["ompl"]["wall"]["median_s"].get<double>(),
                out["ompl"]["wall"]["p95_s"].get<double>(), out["ompl"]["wall"]["max_s"].get<double>());
  return out;
}

}  // namespace roadmap::bench
