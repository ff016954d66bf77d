// roadmap-bench: the paper's Table 1 (docs/spec.md 9) and the speed figures.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <optional>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "camera_scene.h"
#include "cases.h"
#include "refine_figures.h"
#include "roadmap/api/engine.h"
#include "roadmap/api/request.h"
#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/core/tip_direction.h"
#include "roadmap/ik/ik_baseline.h"
#include "roadmap/pipeline/refined_plan.h"
#include "roadmap/store/builder.h"
#include "roadmap/util/command_line.h"
#include "roadmap/util/progress_bar.h"
#include "scene_bench.h"
#include "scene_file.h"
#include "shapes.h"
#include "summary.h"
#ifdef ROADMAP_WITH_OMPL
#include "ompl_peer.h"
#endif
// Last: <resolv.h>, which httplib includes, defines a macro `_res` that breaks Eigen's headers.
#include <httplib.h>

using namespace roadmap;
using namespace roadmap::bench;
using nlohmann::json;

namespace {

const char* kUsage =
    "usage: roadmap-bench --data DIR [--robot NAME] [--cases N] [--seed S] [--threads N] [--json FILE]\n"
    "                     [--build] [--sets no_obstacles,obstacles] [--no-ik] [--reference]\n"
    "                     [--server HOST:PORT] [--obstacle-kind sphere,box,capsule,points]\n"
    "                     [--cloud-points N] [--peer ompl] [--peer-deadline-ms MS] [--batch N]\n"
    "                     [--refine] [--refine-solvers newton,al,slsqp,mma] [--engine] [--mode M]\n"
    "                     [--camera-points N] [--field-voxel M] [--field-bytes N]\n"
    "                     [--scene FILE [--timeout-ms MS] [--profile-ms MS] [--first-case K]]\n"
    "  --data DIR     roadmap store; with --build, the default roadmap is built into it first\n"
    "  --robot NAME   the store's robot to plan for (default: its default robot)\n"
    "  --cases N      cases per set (default 1000)\n"
    "  --seed S       case seed (default 1)\n"
    "  --threads N    planner threads (default: every core)\n"
    "  --json FILE    write the figures as JSON\n"
    "  --reference    use the plain all-pairs relaxation (to compare against the pruned one)\n"
    "  --no-ik        skip the IK baseline\n"
    "  --motion-times in process (no --engine, --server): the time of every motion check, summarized\n"
    "  --engine       in process through the server's engine: the request JSON of --server parsed,\n"
    "                 answered (--mode), rendered and parsed back, without the socket\n"
    "  --mode M       with --engine or --server: the requests' options.refine, auto (the default\n"
    "                 answer, default), none (the exact layered answer), cubes or free\n"
    "  --server H:P   send the same cases to a running roadmap-server (POST /v1/plan, /v1/ik)\n"
    "                 and time the HTTP round trips; --data must be the server's store\n"
    "  --batch N      with --server: send the plans N at a time through POST /v1/plan/batch; each case\n"
    "                 is timed as its batch's round trip divided by the batch size\n"
    "  --obstacle-kind K[,K...]  run the obstacle set with each sphere replaced by a box, a capsule\n"
    "                 (same volume, seeded orientation) or points on its surface (default sphere)\n"
    "  --cloud-points N  with points: one cloud of N points over all spheres instead of 2,000 per sphere\n"
    "  --sets camera  also: one depth-camera-like scene (a table with objects, 640x480 rays; bench/camera_scene.h)\n"
    "                 and --cases plans between free starts and goals\n"
    "  --camera-points N  the camera cloud's points, evenly subsampled from the hits (default 150000; 0: all)\n"
    "  --field-voxel M    the clouds' distance-field voxel, metres (default 0: chosen per cloud)\n"
    "  --field-bytes N    the memory of one cloud's distance field (default 33554432; 0: no field, k-d tree only)\n"
    "  --scene FILE   instead of the sets: the scene of FILE (.json: a PUT /v1/scenes body, {\"obstacles\": [...]}\n"
    "                 or a depth image's or PCD file's body; .pcd: a PCD file in the arm's base frame, 5 mm points)\n"
    "                 uploaded once into an in-process engine, and --cases plans on it between free starts and\n"
    "                 goals, each in the default mode and in \"none\" (and --peer's); bench/scene_bench.h;\n"
    "                 FILE camera: the camera set's scene (--seed, --camera-points)\n"
    "  --timeout-ms MS  with --scene: the plans' options.timeout_ms (default: the server's, 10000)\n"
    "  --profile-ms MS  with --scene: default answers slower than MS run again in process, each stage's time,\n"
    "                 motion checks and relaxation rounds recorded (per_case[].profile)\n"
    "  --first-case K   with --scene: skip the first K of the --cases drawn (to rerun the slow ones)\n"
    "  --peer ompl    also run OMPL RRT-Connect + PathSimplifier on every case with a path (needs a build\n"
    "                 with -DROADMAP_WITH_OMPL=ON); --peer-deadline-ms its deadline (default 60000, the plan's)\n"
    "  --refine       also refine every answer (\"cubes\" and \"free\", in process) and report path quality\n"
    "  --refine-solvers LIST  solvers to compare (default newton)\n"
    "  --direction-tolerance A[,A...]  instead: the sets with a seeded goal direction (the goal configuration's\n"
    "                 own tip tangent turned by 0-30 degrees) and each tolerance A in degrees, in process:\n"
    "                 roadmap, refined (\"cubes\") and IK success checked from the waypoints, and the roadmap's\n"
    "                 time beside the same query without a direction\n";

// Sends the cases through HTTP, as a client would.
class HttpPlanner {
 public:
  explicit HttpPlanner(const std::string& hostport) {
    auto colon = hostport.rfind(':');
    if (colon == std::string::npos) throw UsageError("--server must be HOST:PORT");
    client_ = std::make_unique<httplib::Client>(hostport.substr(0, colon), std::stoi(hostport.substr(colon + 1)));
    client_->set_read_timeout(120, 0);
    client_->set_keep_alive(true);
    client_->set_tcp_nodelay(true);  // else small requests wait for delayed ACKs (40 ms)
  }
  // The answer body; a deadline answer (504) is returned as {"status": "timeout"}.
  json post(const std::string& path, const json& body) {
    auto res = client_->Post(path.c_str(), body.dump(), "application/json");
    if (!res) throw std::runtime_error("HTTP request to " + path + " failed: " + httplib::to_string(res.error()));
    if (res->status == 504) return {{"status", "timeout"}};
    if (res->status != 200)
      throw std::runtime_error(path + " answered " + std::to_string(res->status) + ": " + res->body);
    return json::parse(res->body);
  }

  // PUT of a JSON body (a scene upload): the answer body; anything but 200/201 throws.
  json put(const std::string& path, const json& body) {
    auto res = client_->Put(path.c_str(), body.dump(), "application/json");
    if (!res) throw std::runtime_error("HTTP request to " + path + " failed: " + httplib::to_string(res.error()));
    if (res->status != 200 && res->status != 201)
      throw std::runtime_error(path + " answered " + std::to_string(res->status) + ": " + res->body);
    return json::parse(res->body);
  }

  // Plans through POST /v1/plan/batch, `size` at a time: the outcome of each (as post() gives it) and
  // its share of its batch's round trip.
  std::vector<std::pair<json, double>> planBatches(const std::vector<json>& requests, size_t size) {
    std::vector<std::pair<json, double>> out;
    for (size_t b = 0; b < requests.size(); b += size) {
      json queries(std::vector<json>(requests.begin() + b, requests.begin() + std::min(requests.size(), b + size)));
      auto t0 = std::chrono::steady_clock::now();
      json answer = post("/v1/plan/batch", {{"queries", queries}});
      double share = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / queries.size();
      for (const json& r : answer.at("results")) {
        if (r.contains("error") && r["error"]["code"] != "deadline_exceeded")
          throw std::runtime_error("a batch query failed: " + r.dump());
        out.emplace_back(r.contains("error") ? json{{"status", "timeout"}} : r, share);
      }
    }
    return out;
  }

 private:
  std::unique_ptr<httplib::Client> client_;
};

// mode: the request's options.refine; "auto" (the default answer) leaves it out.
// scene: an uploaded scene the request names instead of obstacles ("": none).
json requestOf(const BenchCase& c, const json& obstacles, const std::string& mode, const std::string& scene = "") {
  json options = {{"timeout_ms", 60000}};
  if (mode != "auto") options["refine"] = mode;
  json request = {{"start", {{"id", c.start_id}}},
                  {"goal", {{"point", {c.goal[0], c.goal[1], c.goal[2]}}}},
                  {"obstacles", obstacles},
                  {"options", options}};
  if (!scene.empty()) request["scene"] = scene;
  return request;
}

// The OMPL peer on one case, into the case's record; its seconds, or a negative value without the peer.
double runPeer(const Roadmap& rm, const BenchCase& c, const ObstacleList& obstacles, double deadline_ms, json& rec) {
#ifdef ROADMAP_WITH_OMPL
  PeerResult p = runOmplPeer(rm, rm.lengths(c.start_id), c.goal, obstacles, 0.0, Metric::Angles, deadline_ms);
  rec["peer_s"] = p.time_ms / 1000.0;
  rec["peer_status"] = p.status;
  rec["peer_goal_samples"] = p.goal_samples;
  if (p.success) {
    rec["peer_cost"] = p.cost;
    rec["peer_waypoints"] = p.waypoints;
  }
  return p.time_ms / 1000.0;
#else
  (void)rm, (void)c, (void)obstacles, (void)deadline_ms, (void)rec;
  throw std::invalid_argument("--peer ompl needs a build with -DROADMAP_WITH_OMPL=ON");
#endif
}

// Median of peer cost / roadmap cost over the cases both solved, the share of those the peer solves cheaper,
// and the share where ours costs no more than the peer's.
json peerCostFigures(const json& per_case) {
  std::vector<double> ratio, alg_cost, peer_cost;
  size_t cheaper = 0, at_most = 0;
  for (const json& rec : per_case)
    if (rec.contains("peer_cost") && rec.contains("alg_cost") && rec["alg_cost"].get<double>() > 0) {
      const double a = rec["alg_cost"].get<double>(), p = rec["peer_cost"].get<double>();
      ratio.push_back(p / a);
      alg_cost.push_back(a);
      peer_cost.push_back(p);
      cheaper += p < a;
      at_most += a <= p;
    }
  Summary s = summarize(ratio);
  const double n = ratio.empty() ? 1.0 : static_cast<double>(ratio.size());
  return {{"both_ok", ratio.size()},
          {"median_cost_ratio_to_alg", s.median},
          {"p95_cost_ratio_to_alg", s.p95},
          {"share_cheaper_than_alg", cheaper / n},
          {"share_alg_at_most_peer", at_most / n},
          {"median_alg_cost", summarize(alg_cost).median},
          {"median_peer_cost", summarize(peer_cost).median}};
}

struct RunOptions {
  bool ik = true, reference = false;
  HttpPlanner* http = nullptr;
  const Engine* engine = nullptr;  // in process through the server's engine (parse, plan, refine, render)
  std::vector<ObstacleKind> kinds{ObstacleKind::Sphere};
  size_t cloud_points = 0;
  uint64_t seed = 1;
  double peer_deadline_ms = 0;                 // > 0: run the OMPL peer too
  size_t batch = 1;                            // > 1 with http: plans through POST /v1/plan/batch
  std::string mode = "auto";                   // with --engine or --server: the requests' options.refine
  const RefineBenchOptions* refine = nullptr;  // path quality of the refinement (in process only)
  std::vector<float>* motion_us = nullptr;     // --motion-times (in process): every motion check's time
  DistanceFieldOptions field;                  // the clouds' distance fields (in process)
  size_t camera_points = 150000;
};

// An outcome fetched ahead (a batch's answer) and its share of the batch's round trip.
struct Prefetched {
  json outcome;
  double seconds = 0;
};

// One case with one obstacle kind, through the planner in process or over HTTP; the record of
// per_case, with the outcome in the server's vocabulary.
json runCase(const Planner& planner, const BenchCase& c, const CaseObstacles& obs, const RunOptions& opt,
             const Prefetched* prefetched) {
  const Roadmap& rm = planner.roadmap();
  const json request = requestOf(c, obs.json, opt.mode, obs.scene);
  auto t0 = std::chrono::steady_clock::now();
  timespec cpu0{}, cpu1{};  // the whole process's CPU time: the planner's pool threads count too
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu0);
  json outcome;
  PlanResult r;
  PlanQuery q;
  if (prefetched) {
    outcome = prefetched->outcome;
  } else if (opt.http) {
    outcome = opt.http->post("/v1/plan", request);
  } else if (opt.engine) {
    try {
      outcome = json::parse(opt.engine->plan(request).dump());  // the server's work but the socket
    } catch (const RequestError& e) {
      if (e.code != ErrorCode::DeadlineExceeded) throw;
      outcome = {{"status", "timeout"}};  // as the HTTP transport counts a 504
    }
  } else {
    q.start_id = c.start_id;
    q.goal_point = c.goal;
    q.obstacles = obs.list;
    q.options.timeout_ms = 60000;
    q.options.record_motion_times = opt.motion_us != nullptr;
    r = planner.plan(q);
    if (opt.motion_us)
      opt.motion_us->insert(opt.motion_us->end(), r.stats.motion_check_us.begin(), r.stats.motion_check_us.end());
    outcome = {{"status", statusName(r.status)},
               {"cost", r.cost},
               {"stats",
                {{"layers", r.stats.layers},
                 {"configs", r.stats.configs},
                 {"relaxations", r.stats.relaxations},
                 {"purged", r.stats.purged},
                 {"edges_checked", r.stats.edges_checked},
                 {"edges_rejected", r.stats.edges_rejected}}}};
    if (r.status == PlanStatus::NoPath) outcome["reason"] = reasonName(r.reason);
  }
  double t =
      prefetched ? prefetched->seconds : std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu1);
  const std::string status = outcome["status"];
  json rec = {{"start_id", c.start_id},
              {"goal_id", c.goal_id},
              {"goal", {c.goal[0], c.goal[1], c.goal[2]}},
              {"alg_s", t},
              {"alg_status", status}};
  if (!prefetched && !opt.http) rec["alg_cpu_s"] = (cpu1.tv_sec - cpu0.tv_sec) + 1e-9 * (cpu1.tv_nsec - cpu0.tv_nsec);
  // The case's spheres (each kind derives from them deterministically); clouds would be megabytes.
  rec["spheres"] = caseObstacles(c, ObstacleKind::Sphere, 0, 0, 0).json;
  if (obs.points) rec["cloud_points"] = obs.points;
  if (outcome.contains("stats"))
    for (const auto& [k, v] : outcome["stats"].items()) rec[k] = v;
  if (status == "ok") rec["alg_cost"] = outcome["cost"];
  if (status == "no_path") rec["reason"] = outcome["reason"];
  if (status == "no_path") return rec;
  if (opt.peer_deadline_ms > 0) runPeer(rm, c, obs.list, opt.peer_deadline_ms, rec);
  std::optional<IkResult> ik;
  if (!opt.ik) {
    if (opt.refine && !opt.http && r.status == PlanStatus::Ok)
      rec["quality"] = refineCase(planner, q, r, nullptr, *opt.refine);
    return rec;
  }
  if (opt.http) {
    auto t1 = std::chrono::steady_clock::now();
    json a = opt.http->post("/v1/ik", request);
    rec["ik_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    rec["ik_status"] = a["status"] == "ok" ? std::string("ok") : a.value("reason", "timeout");
  } else {
    IkOptions io;
    io.deadline = Deadline::afterMs(10000);
    const ValidityChecker validity(rm.robot(), rm.record().disc, obs.list, 0.0);
    ik = runIkBaseline(validity, rm.record().disc, rm.lengths(c.start_id), c.goal, Metric::Angles, io);
    const IkResult& k = *ik;
    rec["ik_s"] = k.time_ms / 1000.0;
    rec["ik_status"] = k.status == PlanStatus::Failed ? reasonName(k.reason) : statusName(k.status);
    if (k.status == PlanStatus::Ok) rec["ik_cost"] = k.cost;
  }
  if (opt.refine && !opt.http && r.status == PlanStatus::Ok)
    rec["quality"] = refineCase(planner, q, r, ik ? &*ik : nullptr, *opt.refine);
  return rec;
}

json summarizeSet(const json& per_case, bool ik, bool peer, const RefineBenchOptions* refine) {
  std::vector<double> alg_s, alg_cpu_s, ik_s, peer_s;
  size_t no_path = 0, alg_ok = 0, alg_timeout = 0, ik_ok = 0, peer_ok = 0;
  uint64_t checked = 0, rejected = 0;
  for (const json& rec : per_case) {
    alg_s.push_back(rec["alg_s"]);
    if (rec.contains("alg_cpu_s")) alg_cpu_s.push_back(rec["alg_cpu_s"]);
    const std::string status = rec["alg_status"];
    if (status == "no_path") {
      ++no_path;
      continue;
    }
    if (status == "ok")
      ++alg_ok;
    else
      ++alg_timeout;
    if (rec.contains("ik_s")) {
      ik_s.push_back(rec["ik_s"]);
      ik_ok += rec["ik_status"] == "ok";
    }
    if (rec.contains("peer_s")) {
      peer_s.push_back(rec["peer_s"]);
      peer_ok += rec["peer_status"] == "ok";
    }
    checked += rec.value("edges_checked", uint64_t{0});
    rejected += rec.value("edges_rejected", uint64_t{0});
  }
  auto stats = [](const Summary& s, double rate) {
    return json{{"success_rate", rate}, {"mean_s", s.mean}, {"median_s", s.median},
                {"p95_s", s.p95},       {"p99_s", s.p99},   {"max_s", s.max}};
  };
  const size_t with_path = per_case.size() - no_path;
  double denom = with_path ? static_cast<double>(with_path) : 1.0;
  json out = {{"cases", per_case.size()},
              {"no_path", no_path},
              {"alg", stats(summarize(alg_s), alg_ok / denom)},
              {"alg_timeouts", alg_timeout},
              {"alg_cpu",
               {{"median_s", summarize(alg_cpu_s).median},
                {"p95_s", summarize(alg_cpu_s).p95},
                {"p99_s", summarize(alg_cpu_s).p99},
                {"max_s", summarize(alg_cpu_s).max}}},
              {"per_case", per_case}};
  if (ik) out["ik"] = stats(summarize(ik_s), ik_ok / denom);
  if (peer) {
    out["peer"] = stats(summarize(peer_s), peer_ok / denom);
    out["peer"]["name"] = "ompl-rrtconnect+simplifier";
    out["peer"].update(peerCostFigures(per_case));
  }
  out["motions"] = {{"edges_checked", checked}, {"edges_rejected", rejected}};
  if (refine) {
    json quality = json::array();
    for (const json& rec : per_case)
      if (rec.contains("quality")) quality.push_back(rec["quality"]);
    out["quality"] = refineSummary(quality, *refine);
  }
  return out;
}

// The set's cases, each run with every obstacle kind in turn (so that a loaded machine
// disturbs the kinds alike). Keys: the set's name, then "obstacles/<kind>" for other kinds.
void runSet(const Planner& planner, const std::string& name, size_t count, const RunOptions& opt, json& sets) {
  std::vector<BenchCase> cases = drawCases(planner, count, name == "obstacles", opt.seed);
  const std::vector<ObstacleKind> kinds =
      name == "obstacles" ? opt.kinds : std::vector<ObstacleKind>{ObstacleKind::Sphere};
  std::vector<json> per_case(kinds.size(), json::array());
  std::vector<std::vector<Prefetched>> batched(kinds.size());
  if (opt.http && opt.batch > 1)
    for (size_t k = 0; k < kinds.size(); ++k) {
      std::vector<json> requests;
      for (size_t i = 0; i < cases.size(); ++i)
        requests.push_back(
            requestOf(cases[i], caseObstacles(cases[i], kinds[k], opt.cloud_points, opt.seed, i).json, opt.mode));
      for (auto& [outcome, seconds] : opt.http->planBatches(requests, opt.batch))
        batched[k].push_back({outcome, seconds});
    }
  ProgressBar bar;
  for (size_t i = 0; i < cases.size(); ++i) {
    for (size_t k = 0; k < kinds.size(); ++k)
      per_case[k].push_back(runCase(planner, cases[i],
                                    caseObstacles(cases[i], kinds[k], opt.cloud_points, opt.seed, i, opt.field), opt,
                                    batched[k].empty() ? nullptr : &batched[k][i]));
    bar.update(name, static_cast<double>(i + 1) / cases.size(),
               std::to_string(i + 1) + "/" + std::to_string(cases.size()));
  }
  for (size_t k = 0; k < kinds.size(); ++k) {
    std::string key = kinds[k] == ObstacleKind::Sphere ? name : name + "/" + kindName(kinds[k]);
    sets[key] = summarizeSet(per_case[k], opt.ik, opt.peer_deadline_ms > 0, opt.refine);
    if (opt.motion_us && !opt.motion_us->empty()) {  // the motion check's figure over every motion checked
      const Summary m = summarize(std::vector<double>(opt.motion_us->begin(), opt.motion_us->end()));
      sets[key]["motion_check_us"] = {{"motions", opt.motion_us->size()},
                                      {"median", m.median},
                                      {"p95", m.p95},
                                      {"p99", m.p99},
                                      {"mean", m.mean},
                                      {"max", m.max}};
      opt.motion_us->clear();
    }
    if (kinds[k] == ObstacleKind::Points) sets[key]["cloud_points"] = opt.cloud_points ? opt.cloud_points : 2000;
  }
}

// The camera scene (bench/camera_scene.h) and `count` plans between uniformly drawn configurations
// that are both free in it (the goal point is the goal configuration's tip).
void runCameraSet(const Planner& planner, size_t count, const RunOptions& opt, json& sets) {
  const Roadmap& rm = planner.roadmap();
  const CameraScene scene = cameraScene(opt.seed, opt.camera_points);
  CaseObstacles obs;
  obs.points = scene.points.size();
  obs.json = json::array();
  if (opt.http || opt.engine) {
    json arr = json::array();
    for (const Eigen::Vector3d& p : scene.points) arr.push_back({p.x(), p.y(), p.z()});
    obs.json.push_back({{"type", "points"}, {"points", arr}, {"radius", scene.point_radius}});
  }
  // Over HTTP the scene goes up once (docs/spec.md 12.2) and every plan names it: the upload's round trip
  // (the body sent, parsed, its tree and field built) is what a camera's new frame costs.
  json upload;
  if (opt.http) {
    auto u0 = std::chrono::steady_clock::now();
    upload = opt.http->put("/v1/scenes/bench-camera", {{"obstacles", obs.json}});
    upload["round_trip_ms"] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - u0).count();
    obs.json = json::array();
    obs.scene = "bench-camera";
    std::fprintf(stderr, "camera: uploaded as scene bench-camera in %.1f ms (server: %.1f ms to prepare)\n",
                 upload["round_trip_ms"].get<double>(), upload["prepare_ms"].get<double>());
  }
  auto t0 = std::chrono::steady_clock::now();
  auto cloud = std::make_shared<PointCloud>(scene.points, scene.point_radius, opt.field);
  const double prepare_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  obs.list.push_back(cloud);
  std::fprintf(stderr, "camera: %zu hits, %zu points, tree and field %.1f ms, field voxel %.4f m, %zu bytes in all\n",
               scene.hits, scene.points.size(), prepare_ms, cloud->field() ? cloud->field()->voxelSize() : 0.0,
               cloud->bytes());
  SplitMix64 rng(opt.seed * 2 + 0xCA);
  std::vector<BenchCase> cases;
  while (cases.size() < count) {
    BenchCase c;
    c.start_id = static_cast<uint32_t>(rng.below(rm.configurationCount()));
    c.goal_id = static_cast<uint32_t>(rng.below(rm.configurationCount()));
    if (planner.collides(c.start_id, obs.list, 0.0) || planner.collides(c.goal_id, obs.list, 0.0)) continue;
    c.goal = rm.tip(c.goal_id);
    cases.push_back(c);
  }
  json per_case = json::array();
  ProgressBar bar;
  for (size_t i = 0; i < cases.size(); ++i) {
    per_case.push_back(runCase(planner, cases[i], obs, opt, nullptr));
    bar.update("camera", static_cast<double>(i + 1) / cases.size(),
               std::to_string(i + 1) + "/" + std::to_string(cases.size()));
  }
  sets["camera"] = summarizeSet(per_case, opt.ik, opt.peer_deadline_ms > 0, opt.refine);
  sets["camera"]["cloud_points"] = scene.points.size();
  sets["camera"]["camera_hits"] = scene.hits;
  sets["camera"]["scene"] = scene.description;
  sets["camera"]["prepare_ms"] = prepare_ms;
  sets["camera"]["field_voxel"] = cloud->field() ? cloud->field()->voxelSize() : 0.0;
  sets["camera"]["cloud_bytes"] = cloud->bytes();
  if (opt.http) sets["camera"]["upload"] = upload;
}

// Builds the default roadmap into the store and returns the build's figures.
json buildDefault(const std::string& data, int threads) {
  BuildOptions opt;
  opt.store_dir = data;
  opt.threads = threads;
  auto t0 = std::chrono::steady_clock::now();
  BuildResult b = buildRoadmap(opt);
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  json figures = {{"roadmap", b.record.id},
                  {"configurations", b.record.configurations},
                  {"nonempty_cubes", b.record.nonempty_cubes},
                  {"wall_s", wall},
                  {"peak_rss_bytes", static_cast<uint64_t>(ru.ru_maxrss) * 1024},
                  {"bytes_on_disk", b.bytes_on_disk},
                  {"threads", b.record.threads}};
  std::fprintf(stderr, "build: %.2f s wall, peak RSS %.0f MiB, %llu bytes on disk\n", wall, ru.ru_maxrss / 1024.0,
               static_cast<unsigned long long>(b.bytes_on_disk));
  return figures;
}

RunOptions runOptionsOf(const CommandLine& cl, HttpPlanner* http, uint64_t seed, RefineBenchOptions& refine) {
  RunOptions run;
  run.ik = !cl.has("no-ik");
  run.reference = cl.has("reference");
  run.http = http;
  run.seed = seed;
  run.batch = static_cast<size_t>(cl.integer("batch", 1, 1, 4096));
  run.mode = cl.str("mode", "auto");
  if (run.mode != "auto" && run.mode != "none" && run.mode != "cubes" && run.mode != "free")
    throw UsageError("--mode must be auto, none, cubes or free");
  run.cloud_points = static_cast<size_t>(cl.integer("cloud-points", 0, 0, 10000000));
  run.camera_points = static_cast<size_t>(cl.integer("camera-points", 150000, 0, 10000000));
  if (cl.has("peer")) {
    if (cl.str("peer", "") != "ompl") throw UsageError("--peer must be ompl");
    run.peer_deadline_ms = static_cast<double>(cl.integer("peer-deadline-ms", 60000, 1, 3600000));
#ifdef ROADMAP_WITH_OMPL
    seedOmplPeer(static_cast<uint32_t>(seed));
#endif
  }
  if (cl.has("refine")) {
    refine.solvers.clear();
    std::string list = cl.str("refine-solvers", "newton") + ",";
    for (size_t at = 0, comma; (comma = list.find(',', at)) != std::string::npos; at = comma + 1)
      if (comma > at) refine.solvers.push_back(list.substr(at, comma - at));
    run.refine = &refine;
  }
  run.kinds.clear();
  std::string kinds = cl.str("obstacle-kind", "sphere");
  for (size_t at = 0; at <= kinds.size();) {
    size_t comma = std::min(kinds.find(',', at), kinds.size());
    run.kinds.push_back(parseObstacleKind(kinds.substr(at, comma - at)));
    at = comma + 1;
  }
  return run;
}

// --- goal directions (docs/spec.md 12.4) -------------------------------------------------------------

// The case's goal direction: the goal configuration's own tip tangent turned by an angle uniform in
// [0, 30] degrees towards a uniformly drawn perpendicular.
Eigen::Vector3d caseDirection(const Roadmap& rm, const BenchCase& c, uint64_t seed, size_t i) {
  SplitMix64 g(seed * 0x9E3779B97F4A7C15ull ^ (0xD1B54A32D192ED03ull * (i + 1)));
  const Eigen::Vector3d t = tipTangentOf(rm.lengths(c.goal_id), rm.robot());
  const double angle = 30.0 * g.unit() * M_PI / 180.0, azimuth = 2 * M_PI * g.unit();
  const Eigen::Vector3d u = t.unitOrthogonal(), v = t.cross(u);
  return std::cos(angle) * t + std::sin(angle) * (std::cos(azimuth) * u + std::sin(azimuth) * v);
}

// Within the tolerance, from the lengths of the last waypoint (not from any answer's own field).
double endAngleDeg(const ArmLengths& last, const RobotDescription& robot, const Eigen::Vector3d& d) {
  const Eigen::Vector3d t = forwardKinematics(last, robot).section_end.back().R.col(2);
  return std::acos(std::clamp(t.normalized().dot(d.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

json runDirectionCase(const Planner& planner, const BenchCase& c, const Eigen::Vector3d& d, double tol,
                      const RunOptions& opt) {
  const Roadmap& rm = planner.roadmap();
  const RobotDescription& robot = rm.robot();
  const Discretization& disc = rm.record().disc;
  PlanQuery q;
  q.start_id = c.start_id;
  q.goal_point = c.goal;
  q.obstacles = obstaclesOf(c);
  q.options.timeout_ms = 60000;
  auto seconds = [](auto t0) { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  auto t0 = std::chrono::steady_clock::now();
  PlanResult plain = planner.plan(q);
  const double plain_s = seconds(t0);
  q.goal_direction = makeTipDirection(d, tol);
  t0 = std::chrono::steady_clock::now();
  PlanResult r = planner.plan(q);
  json rec = {{"start_id", c.start_id},
              {"goal_id", c.goal_id},
              {"alg_s", seconds(t0)},
              {"plain_s", plain_s},
              {"plain_status", statusName(plain.status)},
              {"alg_status", statusName(r.status)},
              {"goal_angle_deg", endAngleDeg(rm.lengths(c.goal_id), robot, d)}};
  if (r.status == PlanStatus::NoPath) {
    rec["reason"] = reasonName(r.reason);
    return rec;
  }
  if (r.status != PlanStatus::Ok) return rec;
  rec["alg_angle_deg"] = endAngleDeg(r.path.waypoints.back().lengths, robot, d);
  rec["alg_within"] = rec["alg_angle_deg"].get<double>() <= tol;
  const Deadline deadline = Deadline::afterMs(10000);
  RefinedPath refined = refineAnswer(planner, q, r, RefineMode::Cubes, deadline);
  rec["refine_ms"] = refined.refine_ms;
  rec["refined_improved"] = refined.improved;
  rec["refined_angle_deg"] = endAngleDeg(refined.waypoints.back(), robot, d);
  rec["refined_within"] =
      rec["refined_angle_deg"].get<double>() <= tol &&
      cubeOf(forwardKinematics(refined.waypoints.back(), robot).tip, disc.cube_size) == cubeOf(c.goal, disc.cube_size);
  rec["refined_cost_ratio"] = r.cost > 0 ? refined.cost / r.cost : 1.0;
  if (!opt.ik) return rec;
  IkOptions io;
  io.deadline = Deadline::afterMs(10000);
  io.direction = q.goal_direction;
  const ValidityChecker validity(robot, disc, q.obstacles, 0.0);
  IkResult k = runIkBaseline(validity, disc, rm.lengths(c.start_id), c.goal, Metric::Angles, io);
  rec["ik_s"] = k.time_ms / 1000.0;
  rec["ik_status"] = k.status == PlanStatus::Failed ? reasonName(k.reason) : statusName(k.status);
  const ArmLengths& last = k.path.waypoints.back().lengths;
  rec["ik_angle_deg"] = endAngleDeg(last, robot, d);
  rec["ik_within"] = k.status == PlanStatus::Ok && rec["ik_angle_deg"].get<double>() <= tol &&
                     (forwardKinematics(last, robot).tip - c.goal).norm() <= disc.cube_size * std::sqrt(3.0);
  return rec;
}

json summarizeDirectionSet(const json& per_case, bool ik) {
  std::vector<double> alg_s, plain_s, ratio, refine_ms, ik_s;
  size_t unreachable = 0, other_no_path = 0, with_path = 0, alg_ok = 0, refined_ok = 0, ik_ok = 0, outside = 0;
  for (const json& rec : per_case) {
    if (rec["alg_status"] == "no_path") {
      (rec["reason"] == "direction_unreachable" ? unreachable : other_no_path) += 1;
      continue;
    }
    if (rec["alg_status"] != "ok") continue;
    ++with_path;
    alg_s.push_back(rec["alg_s"]);
    if (rec["plain_status"] == "ok") {
      plain_s.push_back(rec["plain_s"]);
      ratio.push_back(rec["alg_s"].get<double>() / rec["plain_s"].get<double>());
    }
    alg_ok += rec["alg_within"].get<bool>();
    refined_ok += rec["refined_within"].get<bool>();
    outside += !rec["alg_within"].get<bool>() || !rec["refined_within"].get<bool>();
    refine_ms.push_back(rec["refine_ms"]);
    if (rec.contains("ik_s")) {
      ik_s.push_back(rec["ik_s"]);
      ik_ok += rec["ik_within"].get<bool>();
    }
  }
  const double denom = with_path ? static_cast<double>(with_path) : 1.0;
  auto times = [](const Summary& s) { return json{{"mean_s", s.mean}, {"median_s", s.median}, {"p95_s", s.p95}}; };
  json out = {{"cases", per_case.size()},
              {"direction_unreachable", unreachable},
              {"other_no_path", other_no_path},
              {"with_path", with_path},
              {"alg_success", alg_ok / denom},
              {"refined_success", refined_ok / denom},
              {"ok_outside_tolerance", outside},
              {"alg", times(summarize(alg_s))},
              {"plain", times(summarize(plain_s))},
              {"median_time_ratio", summarize(ratio).median},
              {"refine_ms", {{"median", summarize(refine_ms).median}, {"p95", summarize(refine_ms).p95}}},
              {"per_case", per_case}};
  if (ik) {
    out["ik_success"] = ik_ok / denom;
    out["ik"] = times(summarize(ik_s));
  }
  return out;
}

void runDirectionSets(const Planner& planner, const std::string& sets, size_t count, const std::string& tolerances,
                      const RunOptions& opt, json& report) {
  std::vector<double> tols;
  for (size_t at = 0; at <= tolerances.size();) {
    size_t comma = std::min(tolerances.find(',', at), tolerances.size());
    const double a = std::atof(tolerances.substr(at, comma - at).c_str());
    if (!(a > 0 && a <= 180)) throw UsageError("--direction-tolerance: each tolerance in (0, 180] degrees");
    tols.push_back(a);
    at = comma + 1;
  }
  for (const char* name : {"no_obstacles", "obstacles"}) {
    if (sets.find("," + std::string(name) + ",") == std::string::npos) continue;
    const std::vector<BenchCase> cases = drawCases(planner, count, std::string(name) == "obstacles", opt.seed);
    ProgressBar bar;
    for (double tol : tols) {
      json per_case = json::array();
      for (size_t i = 0; i < cases.size(); ++i) {
        per_case.push_back(
            runDirectionCase(planner, cases[i], caseDirection(planner.roadmap(), cases[i], opt.seed, i), tol, opt));
        bar.update(std::string(name) + " " + std::to_string(static_cast<int>(tol)) + " deg",
                   static_cast<double>(i + 1) / cases.size(),
                   std::to_string(i + 1) + "/" + std::to_string(cases.size()));
      }
      json s = summarizeDirectionSet(per_case, opt.ik);
      std::printf(
          "%-13s tol %5.1f deg  cases %4zu  unreachable %3zu  other no_path %3zu  roadmap %.1f%%  refined %.1f%%", name,
          tol, cases.size(), s["direction_unreachable"].get<size_t>(), s["other_no_path"].get<size_t>(),
          100 * s["alg_success"].get<double>(), 100 * s["refined_success"].get<double>());
      if (opt.ik) std::printf("  ik %.1f%%", 100 * s["ik_success"].get<double>());
      std::printf(
          "  |  roadmap median %.4f s p95 %.4f s (point-only %.4f s; per-case ratio median %.3f)"
          "  refine median %.2f ms  ok outside tolerance %zu\n",
          s["alg"]["median_s"].get<double>(), s["alg"]["p95_s"].get<double>(), s["plain"]["median_s"].get<double>(),
          s["median_time_ratio"].get<double>(), s["refine_ms"]["median"].get<double>(),
          s["ok_outside_tolerance"].get<size_t>());
      report["direction"][name][std::to_string(static_cast<int>(tol))] = s;
    }
  }
}

void printSummary(const json& report) {
  for (const auto& [name, set] : report["sets"].items()) {
    std::printf(
        "%-17s cases %4d  no_path %4d  alg %.1f%%  mean %.4f s  median %.4f s  p95 %.4f s  p99 %.4f s"
        "  max %.4f s",
        name.c_str(), set["cases"].get<int>(), set["no_path"].get<int>(),
        100 * set["alg"]["success_rate"].get<double>(), set["alg"]["mean_s"].get<double>(),
        set["alg"]["median_s"].get<double>(), set["alg"]["p95_s"].get<double>(), set["alg"]["p99_s"].get<double>(),
        set["alg"]["max_s"].get<double>());
    std::printf("  cpu median %.4f s  p95 %.4f s  p99 %.4f s  max %.4f s  timeouts %d",
                set["alg_cpu"]["median_s"].get<double>(), set["alg_cpu"]["p95_s"].get<double>(),
                set["alg_cpu"]["p99_s"].get<double>(), set["alg_cpu"]["max_s"].get<double>(),
                set["alg_timeouts"].get<int>());
    if (set.contains("ik"))
      std::printf("  |  ik %.1f%%  mean %.4f s  median %.4f s  p95 %.4f s",
                  100 * set["ik"]["success_rate"].get<double>(), set["ik"]["mean_s"].get<double>(),
                  set["ik"]["median_s"].get<double>(), set["ik"]["p95_s"].get<double>());
    if (set.contains("peer"))
      std::printf("  |  ompl %.1f%%  median %.4f s  p95 %.4f s  cost/alg median %.3f",
                  100 * set["peer"]["success_rate"].get<double>(), set["peer"]["median_s"].get<double>(),
                  set["peer"]["p95_s"].get<double>(), set["peer"]["median_cost_ratio_to_alg"].get<double>());
    if (set.contains("motion_check_us"))
      std::printf("  |  motion check median %.2f us  p95 %.2f us  p99 %.2f us  mean %.2f us",
                  set["motion_check_us"]["median"].get<double>(), set["motion_check_us"]["p95"].get<double>(),
                  set["motion_check_us"]["p99"].get<double>(), set["motion_check_us"]["mean"].get<double>());
    std::printf("  |  motions rejected %llu of %llu\n",
                static_cast<unsigned long long>(set["motions"]["edges_rejected"].get<uint64_t>()),
                static_cast<unsigned long long>(set["motions"]["edges_checked"].get<uint64_t>()));
    if (set.contains("quality"))
      for (const auto& [solver, modes] : set["quality"].items())
        for (const auto& [mode, qa] : modes.items())
          std::printf(
              "  refine %-6s %-5s cost/none median %.3f p90 %.3f  <= IK %.1f%% of %d  colliding %d  "
              "refused %d  ms median %.2f p95 %.2f  cpu median %.2f p95 %.2f\n",
              solver.c_str(), mode.c_str(), qa["median_cost_ratio"].get<double>(), qa["p90_cost_ratio"].get<double>(),
              100 * qa["at_or_below_ik"].get<double>(), qa["cases_with_ik"].get<int>(),
              qa["colliding_motions"].get<int>(), qa["motions_rejected"].get<int>(), qa["median_ms"].get<double>(),
              qa["p95_ms"].get<double>(), qa["median_cpu_ms"].get<double>(), qa["p95_cpu_ms"].get<double>());
  }
}

}  // namespace

int main(int argc, char** argv) {
  return runTool("roadmap-bench", kUsage, argc, argv, [&]() -> int {
    CommandLine cl(argc, argv,
                   {"data",
                    "cases",
                    "seed",
                    "threads",
                    "json",
                    "sets",
                    "server",
                    "obstacle-kind",
                    "cloud-points",
                    "peer",
                    "peer-deadline-ms",
                    "batch",
                    "refine-solvers",
                    "mode",
                    "direction-tolerance",
                    "camera-points",
                    "field-voxel",
                    "field-bytes",
                    "scene",
                    "timeout-ms",
                    "profile-ms",
                    "first-case",
                    "robot"},
                   {"build", "no-ik", "reference", "refine", "engine", "motion-times"});
    if (!cl.has("data")) throw UsageError("--data DIR is required");
    const std::string data = cl.str("data", "");
    const size_t cases = static_cast<size_t>(cl.integer("cases", 1000, 1, 1000000));
    const uint64_t seed = static_cast<uint64_t>(cl.integer("seed", 1, 0, 1ll << 62));
    const int threads = static_cast<int>(cl.integer("threads", 0, 0, 1024));
    json report;
    if (cl.has("build")) report["build"] = buildDefault(data, threads);
    OpenOptions open;
    open.threads = threads;
    auto rm = cl.has("robot") ? Roadmap::openNewest(data, cl.str("robot", ""), open)
                              : Roadmap::openNewest(data, open);  // verification also warms the page cache
    ThreadPool pool(threads);
    Planner planner(rm, &pool, cl.has("reference") ? relaxLayerAllPairs : relaxLayerTiled);
    std::unique_ptr<HttpPlanner> http;
    if (cl.has("server")) http = std::make_unique<HttpPlanner>(cl.str("server", ""));
    EngineLimits limits;
    limits.field_voxel_size = cl.number("field-voxel", 0, 0, kFieldMaxVoxel);
    limits.field_max_bytes = static_cast<size_t>(cl.integer("field-bytes", 32 << 20, 0, 1ll << 34));
    limits.max_points = 10000000;  // the camera scene
    std::unique_ptr<Engine> engine;
    if (cl.has("engine") && !http) engine = std::make_unique<Engine>(rm, &pool, limits);
    report["transport"] = http     ? (cl.has("batch") ? "http-batch" : "http")
                          : engine ? "in-process-engine"
                                   : "in-process";
    report["roadmap"] = rm->id();
    report["robot"] = rm->record().robot_name;
    report["sections"] = rm->robot().sectionCount();
    report["configurations"] = rm->configurationCount();
    report["threads"] = pool.size();
    report["seed"] = seed;
    RefineBenchOptions refine;
    RunOptions run = runOptionsOf(cl, http.get(), seed, refine);
    run.engine = engine.get();
    std::vector<float> motion_us;
    if (cl.has("motion-times")) {
      if (engine || http) throw UsageError("--motion-times runs in process: without --engine or --server");
      run.motion_us = &motion_us;
    }
    run.field = fieldOptionsFor(*rm, limits, 0.0);
    if (cl.has("scene")) {
      SceneBenchOptions so;
      so.cases = cases;
      so.seed = seed;
      so.timeout_ms = cl.number("timeout-ms", 0, 0, 3600000);
      so.profile_ms = cl.number("profile-ms", 0, 0, 3600000);
      so.first_case = static_cast<size_t>(cl.integer("first-case", 0, 0, 1000000));
      if (run.peer_deadline_ms > 0)
        so.peer = [&](const BenchCase& c, const ObstacleList& list, json& rec) {
          runPeer(*rm, c, list, run.peer_deadline_ms, rec);
        };
      const std::string file = cl.str("scene", "");
      json body;
      if (file == "camera") {  // the bench's own depth-camera scene (bench/camera_scene.h), as a body
        const CameraScene scene = cameraScene(seed, run.camera_points);
        json points = json::array();
        for (const Eigen::Vector3d& p : scene.points) points.push_back({p.x(), p.y(), p.z()});
        body = {{"obstacles", {{{"type", "points"}, {"points", points}, {"radius", scene.point_radius}}}}};
      } else {
        body = loadSceneFile(file);
      }
      report["scene"] = runSceneSet(planner, rm, &pool, limits, body, so);
      report["scene"]["file"] = cl.str("scene", "");
      if (cl.has("json")) {
        std::ofstream out(cl.str("json", ""));
        out << report.dump(1) << "\n";
        if (!out) throw std::runtime_error("cannot write " + cl.str("json", ""));
      }
      return 0;
    }
    const std::string sets = "," + cl.str("sets", "no_obstacles,obstacles") + ",";
    if (cl.has("direction-tolerance")) {
      runDirectionSets(planner, sets, cases, cl.str("direction-tolerance", ""), run, report);
      if (cl.has("json")) {
        std::ofstream out(cl.str("json", ""));
        out << report.dump(1) << "\n";
        if (!out) throw std::runtime_error("cannot write " + cl.str("json", ""));
      }
      return 0;
    }
    for (const char* name : {"no_obstacles", "obstacles"})
      if (sets.find("," + std::string(name) + ",") != std::string::npos)
        runSet(planner, name, cases, run, report["sets"]);
    if (sets.find(",camera,") != std::string::npos) runCameraSet(planner, cases, run, report["sets"]);
    printSummary(report);
    if (cl.has("json")) {
      std::ofstream out(cl.str("json", ""));
      out << report.dump(1) << "\n";
      if (!out) throw std::runtime_error("cannot write " + cl.str("json", ""));
    }
    return 0;
  });
}
