#include "roadmap/pipeline/portfolio_plan.h"

#include <chrono>
#include <cmath>

#include "roadmap/ik/ik_baseline.h"
#include "roadmap/motion/motion_check.h"

namespace roadmap {

const char* stageName(PortfolioStage stage) {
  switch (stage) {
    case PortfolioStage::Direct:
      return "direct";
    case PortfolioStage::Sampling:
      return "sampling";
    case PortfolioStage::Ik:
      return "ik";
    case PortfolioStage::Roadmap:
      return "roadmap";
  }
  return "direct";
}

namespace {

std::vector<CubeKey> tipCubes(const std::vector<ArmLengths>& path, const Roadmap& rm) {
  std::vector<CubeKey> cubes;
  for (const ArmLengths& l : path) cubes.push_back(cubeOf(forwardKinematics(l, rm.robot()).tip, rm.cubeSize()));
  return cubes;
}

// The IK baseline's run from the start configuration, as a seed answer that ends in the goal's cube, or
// nothing (failed, collided, or its refinement could not bring the end into the goal's cube).
std::optional<RefinedPath> ikStage(const Planner& planner, const PlanQuery& q, const CubeKey& goal_cube,
                                   const ValidityChecker& validity, int max_iterations) {
  const Roadmap& rm = planner.roadmap();
  IkOptions opt;
  opt.max_iterations = max_iterations;
  opt.deadline = validity.deadline();
  opt.direction = q.goal_direction;
  IkResult ik = runIkBaseline(validity, rm.record().disc, rm.lengths(*q.start_id), q.goal_point, q.options.metric, opt);
  if (ik.status != PlanStatus::Ok) return std::nullopt;
  PlanResult seed;
  seed.status = PlanStatus::Ok;
  seed.path = ik.path;
  seed.path.waypoints.front().id = q.start_id;
  seed.cost = ik.cost;
  seed.cube_path = ik.cube_path;
  seed.cube_path.back() = goal_cube;  // the refinement's target for the end
  seed.stats.min_clearance = ik.min_clearance;
  RefinedPath refined = refineAnswer(planner, q, seed, RefineMode::Free, validity, nullptr, /*ik_seed=*/false);
  const ArmPose end = forwardKinematics(refined.waypoints.back(), rm.robot());
  if (!(cubeOf(end.tip, rm.cubeSize()) == goal_cube)) return std::nullopt;
  if (q.goal_direction && !q.goal_direction->accepts(tipTangent(end))) return std::nullopt;
  refined.roadmap_cost = INFINITY;  // not a roadmap answer
  return refined;
}

// The min_clearance of a certified path (docs/spec.md 10.1) within kClearanceTolerance; past the
// deadline, the certificates' own lower bound of each motion (as an incumbent's).
double answerClearance(const ValidityChecker& validity, const std::vector<ArmLengths>& path) {
  const MotionClearance sharp = validity.pathClearance(path, Deadline());
  if (!sharp.timed_out && sharp.clear)
    return sharp.min_clearance;  // else (clear by less than a verdict's
                                 // precision) the certificates' bound
  double bound = INFINITY;
  for (size_t i = 0; i + 1 < path.size(); ++i)
    bound = std::min(bound, validity.certify(path[i], path[i + 1], Deadline()).min_clearance);
  if (path.size() == 1) bound = validity.motionClearance(path[0], path[0], Deadline()).min_clearance;
  return bound;
}

}  // namespace

PortfolioAnswer planPortfolio(const Planner& planner, const PlanQuery& q, Deadline deadline,
                              const PortfolioOptions& options) {
  return planPortfolio(planner, q, planner.validityOf(q, std::move(deadline)), options);
}

PortfolioAnswer planPortfolio(const Planner& planner, const PlanQuery& q, const ValidityChecker& validity,
                              const PortfolioOptions& options) {
  const Deadline& deadline = validity.deadline();
  const auto t0 = std::chrono::steady_clock::now();
  const Roadmap& rm = planner.roadmap();
  const CubeKey goal_cube = cubeOf(q.goal_point, rm.cubeSize());
  PortfolioAnswer out;
  std::optional<RefinedPath> best;
  auto consider = [&](RefinedPath candidate, PortfolioStage stage) {
    out.stage_times.back().cost = candidate.cost;
    if (best && !(candidate.cost < best->cost)) return;  // ties keep the earlier stage
    best = std::move(candidate);
    out.stage = stage;
  };
  // Without a finite lower bound (none known, or max_step: the direct pairs are not every path's) no stage
  // is good enough before the roadmap's.
  auto goodEnough = [&] {
    return best && std::isfinite(out.lower_bound) && best->cost <= (1.0 + options.margin) * out.lower_bound;
  };
  // A negative margin asks for every stage in full, the cheapest answer winning. Otherwise a direct or sampled
  // answer is the answer, IK's short run aside (docs/http.md says why).
  const bool exhaustive = options.margin < 0;
  auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  };
  auto finish = [&] {
    out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };

  // max_step bounds the grid steps between consecutive waypoints, which only the roadmap's own pairs keep:
  // the answer is the exact layered one, unrefined.
  if (q.options.max_step) {
    out.result = planner.plan(q, validity);
    out.stage = PortfolioStage::Roadmap;
    if (out.result.status != PlanStatus::Ok) return finish();
    out.deadline_hit = out.result.deadline_hit;
    out.optimal = !out.result.deadline_hit;
    if (out.optimal) out.roadmap_cost = out.result.cost;
    out.path = refineAnswer(planner, q, out.result, RefineMode::None, validity, nullptr, /*ik_seed=*/false);
    return finish();
  }
  // The stages' answers without their sharp min_clearance: it is computed once, for the answer kept.
  PlanQuery sq = q;
  sq.options.answer_clearance = false;
  // Start and goal in one cube: planDirect runs the roadmap query itself.
  const CubeKey start_cube = cubeOf(q.start_id ? rm.tip(*q.start_id) : q.start_point, rm.cubeSize());
  const bool same_cube = start_cube == goal_cube;
  auto t = std::chrono::steady_clock::now();
  PlanResult direct = planner.planDirect(sq, validity, options.direct_rejections);
  out.stage_times.push_back({PortfolioStage::Direct, since(t), 0, INFINITY, direct.stats});
  out.result = direct;
  out.lower_bound = same_cube ? INFINITY : direct.lower_bound;
  if (direct.status == PlanStatus::Timeout) return finish();
  if (direct.status == PlanStatus::NoPath && !(same_cube && direct.reason == PlanReason::Disconnected)) return finish();
  if (direct.status == PlanStatus::Ok) {
    if (same_cube && !direct.deadline_hit) out.roadmap_cost = direct.cost;
    t = std::chrono::steady_clock::now();
    consider(refineAnswer(planner, sq, direct, RefineMode::Free, validity, nullptr, /*ik_seed=*/false),
             same_cube ? PortfolioStage::Roadmap : PortfolioStage::Direct);
    out.stage_times.back().refine_ms = since(t);
  }
  // No direct answer among obstacles: a sampled path, refined, as the first incumbent.
  if (!best && !same_cube && q.start_id && !q.obstacles.empty() && !deadline.expired()) {
    t = std::chrono::steady_clock::now();
    PlanResult sampled = planSampled(planner, sq, validity, options.sampling);
    out.stage_times.push_back({PortfolioStage::Sampling, since(t), 0, INFINITY, sampled.stats});
    if (sampled.status == PlanStatus::Ok) {
      t = std::chrono::steady_clock::now();
      consider(refineAnswer(planner, sq, sampled, RefineMode::Free, validity, nullptr, /*ik_seed=*/false),
               PortfolioStage::Sampling);
      out.stage_times.back().refine_ms = since(t);
    }
  }
  const bool sampled = best && out.stage == PortfolioStage::Sampling;
  if (!goodEnough() && !(same_cube && best) && q.start_id && !deadline.expired() && (!sampled || exhaustive)) {
    t = std::chrono::steady_clock::now();
    const int iterations = best && !exhaustive ? options.improving_ik_iterations : options.ik_max_iterations;
    std::optional<RefinedPath> ik = ikStage(planner, sq, goal_cube, validity, iterations);
    out.stage_times.push_back({PortfolioStage::Ik, since(t), 0, INFINITY, PlanStats()});
    if (ik) consider(std::move(*ik), PortfolioStage::Ik);
  }
  bool roadmap_proven = same_cube && direct.status == PlanStatus::Ok && !direct.deadline_hit;
  if (!goodEnough() && !same_cube && !deadline.expired() && (!best || exhaustive)) {
    t = std::chrono::steady_clock::now();
    PlanQuery bounded = sq;
    bounded.options.incumbent_after_checks = options.roadmap_checks;
    bounded.options.incumbent_after_relaxations = options.roadmap_relaxations;
    PlanResult r = planner.plan(bounded, validity);
    out.stage_times.push_back({PortfolioStage::Roadmap, since(t), 0, INFINITY, r.stats});
    if (r.status == PlanStatus::Ok) {
      if (!r.deadline_hit) out.roadmap_cost = r.cost;  // an incumbent is not the optimum
      roadmap_proven = !r.deadline_hit;
      t = std::chrono::steady_clock::now();
      RefinedPath refined = refineAnswer(planner, sq, r, RefineMode::Free, validity, nullptr, /*ik_seed=*/false);
      out.stage_times.back().refine_ms = since(t);
      consider(std::move(refined), PortfolioStage::Roadmap);
      if (out.stage == PortfolioStage::Roadmap) out.result = r;
    } else if (!best) {
      out.result = r;  // NoPath or Timeout, nothing certified before
      return finish();
    }
  }
  out.optimal = best && out.stage == PortfolioStage::Roadmap && roadmap_proven;
  // Every stage had its say unless the deadline passed (docs/spec.md 12.1).
  out.deadline_hit = deadline.expired() || direct.deadline_hit;
  if (!best) {  // nothing certified and the deadline passed
    out.result.status = PlanStatus::Timeout;
    out.result.detail = "the query exceeded its deadline of " + std::to_string(q.options.timeout_ms) + " ms";
    return finish();
  }
  out.path = std::move(*best);
  if (!q.obstacles.empty() && std::isnan(out.path.min_clearance))
    out.path.min_clearance = answerClearance(validity, out.path.waypoints);
  out.result.status = PlanStatus::Ok;
  out.result.cost = out.path.cost;
  if (out.stage != PortfolioStage::Roadmap) out.result.cube_path = tipCubes(out.path.waypoints, rm);
  return finish();
}

}  // namespace roadmap
