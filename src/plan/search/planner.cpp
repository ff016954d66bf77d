#include "roadmap/search/planner.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "clear_layered_search.h"
#include "collision_purge.h"
#include "roadmap/search/cube_path.h"

namespace roadmap {

Planner::Planner(std::shared_ptr<const Roadmap> roadmap, ThreadPool* pool, LayerRelaxationFn relax)
    : roadmap_(std::move(roadmap)), pool_(pool), relax_(relax) {
  const SampleSet& samples = roadmap_->samples();
  for (Metric m : kMetrics)
    for (int j = 0; j < samples.sectionCount(); ++j) {
      const SectionSamples& section = samples.section(j);
      std::vector<double> table(2 * section.size());
      for (int s = 0; s < section.size(); ++s) sectionFeature(section[s], m, &table[2 * s]);
      section_features_[static_cast<int>(m)].push_back(std::move(table));
    }
}

Feature Planner::feature(uint32_t id, Metric metric) const {
  const PerSection<std::vector<double>>& tables = section_features_[static_cast<int>(metric)];
  SectionOrdinals o = roadmap_->ordinals(id);
  Feature f;
  for (int i = 0; i < tables.size(); ++i) {
    f.v[2 * i] = tables[i][2 * o.s[i]];
    f.v[2 * i + 1] = tables[i][2 * o.s[i] + 1];
  }
  return f;
}

GridSteps Planner::steps(uint32_t id) const {
  SectionOrdinals o = roadmap_->ordinals(id);
  GridSteps g{};
  const SampleSet& samples = roadmap_->samples();
  for (int i = 0; i < samples.sectionCount(); ++i) {
    g[2 * i] = static_cast<int8_t>(samples.section(i)[o.s[i]].j1);
    g[2 * i + 1] = static_cast<int8_t>(samples.section(i)[o.s[i]].j2);
  }
  return g;
}

bool Planner::collides(uint32_t id, const ObstacleList& obstacles, double arm_radius) const {
  if (obstacles.empty()) return false;
  return inCollision(roadmap_->samples().pose(roadmap_->ordinals(id)), roadmap_->robot(), obstacles, arm_radius);
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr size_t kPurgeChunk = 256;

struct Timeout {};

// Per-query state: which cubes are known free or blocked under this query's obstacles.
class QueryContext {
 public:
  QueryContext(const Planner& planner, const PlanQuery& q, ThreadPool* pool, Deadline deadline, PlanStats& stats)
      : rm_(planner.roadmap()), q_(q), pool_(pool), deadline_(deadline), stats_(stats) {
    if (!q.obstacles.empty()) purge_.emplace(rm_.samples(), rm_.robot(), q.obstacles, q.options.arm_radius);
  }

  void checkDeadline() const {
    if (deadline_.expired()) throw Timeout{};
  }

  // The collision-free configurations of a cube, in increasing id order.
  const std::vector<uint32_t>& freeConfigs(uint64_t cube) {
    auto it = free_.find(cube);
    if (it != free_.end()) return it->second;
    const CubeKey key = rm_.grid().key(cube);
    IdSpan ids = rm_.configsIn(key);
    rm_.checkIds(ids, key);  // once per cube and query; every id used later comes from here
    std::vector<uint32_t> out;
    if (q_.obstacles.empty()) {
      out.assign(ids.begin(), ids.end());
    } else {
      std::vector<char> hit(ids.size(), 0);
      const std::vector<const Obstacle*> near = purge_->nearCube(cubeCenter(key, rm_.cubeSize()), 0.5 * rm_.cubeSize());
      std::atomic<bool> late{false};
      auto task = [&](size_t t) {
        if (deadline_.expired()) {
          late = true;
          return;
        }
        size_t end = std::min(ids.size(), (t + 1) * kPurgeChunk);
        purge_->verdicts(ids.first + t * kPurgeChunk, end - t * kPurgeChunk, near, hit.data() + t * kPurgeChunk);
      };
      runTasks(pool_, (ids.size() + kPurgeChunk - 1) / kPurgeChunk, task);
      if (late) throw Timeout{};
      for (size_t i = 0; i < ids.size(); ++i)
        if (!hit[i]) out.push_back(ids.first[i]);
      stats_.purged += ids.size() - out.size();
    }
    return free_.emplace(cube, std::move(out)).first->second;
  }

  // The goal layer (docs/spec.md 12.4): the free configurations of the goal cube, those whose tip tangent
  // the goal direction accepts when there is one.
  const std::vector<uint32_t>& goalConfigs(uint64_t cube) {
    const std::vector<uint32_t>& free = freeConfigs(cube);
    if (!q_.goal_direction) return free;
    if (!goal_) {
      goal_.emplace();
      for (uint32_t id : free)
        if (accepts(id)) goal_->push_back(id);
    }
    return *goal_;
  }
  // Does some configuration of the cube, obstacles aside, point within the tolerance? (No purge.)
  bool someAccepted(const CubeKey& key) const {
    IdSpan ids = rm_.configsIn(key);
    rm_.checkIds(ids, key);
    for (uint32_t id : ids)
      if (accepts(id)) return true;
    return false;
  }
  bool accepts(uint32_t id) const {
    return q_.goal_direction->accepts(tipTangent(rm_.samples().pose(rm_.ordinals(id))));
  }

  // May the cube lie on the cube path? Non-empty, not wholly inside an obstacle, not found blocked.
  // (A cube holding a free configuration is never wholly inside one: its tip lies in the cube.)
  // The search asks again for the same cubes at every rerun; the answer is kept (a point cloud's
  // coverage test costs tens of tree queries).
  bool usable(uint64_t cube) {
    if (blocked_.count(cube)) return false;
    auto [it, fresh] = usable_.try_emplace(cube, false);
    if (fresh) it->second = usableUncached(cube);
    return it->second;
  }
  void block(uint64_t cube) {
    if (blocked_.insert(cube).second) ++stats_.cubes_blocked;
  }

 private:
  const Roadmap& rm_;
  const PlanQuery& q_;
  ThreadPool* pool_;
  Deadline deadline_;
  PlanStats& stats_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> free_;
  std::optional<std::vector<uint32_t>> goal_;  // the goal cube's accepted free configurations
  bool usableUncached(uint64_t cube) const {
    CubeKey key = rm_.grid().key(cube);
    if (rm_.configsIn(key).empty()) return false;
    Eigen::Vector3d c = cubeCenter(key, rm_.cubeSize());
    for (const auto& ob : q_.obstacles)
      if (ob->coversBox(c, 0.5 * rm_.cubeSize(), q_.options.arm_radius)) return false;
    return true;
  }

  std::unordered_set<uint64_t> blocked_;
  std::unordered_map<uint64_t, bool> usable_;  // before blocking
  std::optional<CollisionPurge> purge_;        // with obstacles only
};

PlanResult noPath(PlanReason reason, std::string detail) {
  PlanResult r;
  r.status = PlanStatus::NoPath;
  r.reason = reason;
  r.detail = std::move(detail);
  return r;
}

// The ends of the query: a no-path answer if they rule a path out, else nothing.
std::optional<PlanResult> checkEnds(const Planner& planner, const PlanQuery& q, QueryContext& ctx, const CubeKey& qs,
                                    const CubeKey& qt) {
  const Roadmap& rm = planner.roadmap();
  if (rm.configsIn(qt).empty())
    return noPath(PlanReason::GoalOutsideWorkspace, "the goal's cube holds no configuration of the roadmap");
  if (q.start_id) {
    if (planner.collides(*q.start_id, q.obstacles, q.options.arm_radius))
      return noPath(PlanReason::StartInCollision, "the start configuration touches an obstacle");
  } else if (rm.configsIn(qs).empty()) {
    return noPath(PlanReason::StartOutsideWorkspace, "the start point's cube holds no configuration of the roadmap");
  }
  if (q.goal_direction && !ctx.someAccepted(qt))
    return noPath(PlanReason::DirectionUnreachable, "no configuration of the goal's cube has its tip tangent within " +
                                                        std::to_string(q.goal_direction->tolerance_deg) +
                                                        " degrees of the goal direction");
  if (ctx.goalConfigs(rm.grid().index(qt)).empty())
    return noPath(PlanReason::GoalBlocked,
                  q.goal_direction
                      ? "every configuration of the goal's cube within the direction's tolerance touches an obstacle"
                      : "every configuration of the goal's cube touches an obstacle");
  if (!q.start_id && ctx.freeConfigs(rm.grid().index(qs)).empty())
    return noPath(PlanReason::StartInCollision, "every configuration of the start point's cube touches an obstacle");
  return std::nullopt;
}

// Cube path over usable cubes; a cube found without free configuration leaves the graph.
std::optional<CubePath> findCubePath(const CubeGrid& grid, QueryContext& ctx, const CubeKey& qs, const CubeKey& qt,
                                     PlanStats& stats) {
  auto usable = [&](uint64_t c) { return ctx.usable(c); };
  for (;;) {
    ctx.checkDeadline();
    ++stats.cube_searches;
    std::optional<CubePath> path = shortestCubePath(grid, qs, qt, usable);
    if (!path) return path;
    bool all_free = true;
    for (size_t i = 1; i < path->cubes.size(); ++i) {
      uint64_t c = grid.index(path->cubes[i]);
      if (ctx.freeConfigs(c).empty()) {
        ctx.block(c);
        all_free = false;
      }
    }
    if (all_free) return path;
  }
}

// The path of roadmap configurations `ids`.
Path pathOf(const Roadmap& rm, const std::vector<uint32_t>& ids) {
  Path path;
  for (uint32_t id : ids) path.waypoints.push_back({rm.lengths(id), id});
  return path;
}

// The metric's points (and grid steps, with max_step) of a layer's configurations.
LayerPoints pointsOf(const Planner& planner, const std::vector<uint32_t>& ids, const PlanOptions& opt) {
  LayerPoints p;
  p.features.resize(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) p.features[i] = planner.feature(ids[i], opt.metric);
  if (opt.max_step) {
    p.steps.resize(ids.size());
    for (size_t i = 0; i < ids.size(); ++i) p.steps[i] = planner.steps(ids[i]);
  }
  return p;
}

// The minimum-cost layered path over the pairs whose motion is clear (docs/spec.md 10.1).
ClearLayeredPath searchLayers(const Planner& planner, const PlanQuery& q, ThreadPool* pool, LayerRelaxationFn relax,
                              const ValidityChecker& validity,
                              const std::vector<const std::vector<uint32_t>*>& layer_ids, uint64_t max_rejections,
                              PlanStats& stats) {
  const Roadmap& rm = planner.roadmap();
  const Deadline& deadline = validity.deadline();
  ClearLayeredSearchInput in;
  in.layers = &layer_ids;
  for (const auto* ids : layer_ids) in.points.push_back(pointsOf(planner, *ids, q.options));
  in.roadmap = &rm;
  in.validity = &validity;
  in.control.metric = q.options.metric;
  in.control.feature_dims = 2 * rm.robot().sectionCount();
  in.control.max_step = q.options.max_step;
  in.control.pool = pool;
  in.control.deadline = deadline;
  in.relax = relax;
  in.max_rejections = max_rejections;
  in.answer_clearance = q.options.answer_clearance;
  if (q.options.incumbent_after_checks) in.incumbent_after_checks = q.options.incumbent_after_checks;
  if (q.options.incumbent_after_relaxations) in.incumbent_after_relaxations = q.options.incumbent_after_relaxations;
  if (q.options.record_motion_times) in.motion_us = &stats.motion_check_us;
  ClearLayeredPath found = searchClearLayeredPath(std::move(in));
  stats.relaxations += found.relaxations;
  stats.edges_checked = found.edges_checked;
  stats.edges_rejected = found.edges_rejected;
  stats.rounds = found.rounds;
  stats.min_clearance = found.min_clearance;
  return found;
}

PlanResult planInner(const Planner& planner, const PlanQuery& q, ThreadPool* pool, LayerRelaxationFn relax,
                     const ValidityChecker& validity, PlanStats& stats) {
  const Roadmap& rm = planner.roadmap();
  const Deadline& deadline = validity.deadline();
  const CubeGrid& grid = rm.grid();
  QueryContext ctx(planner, q, pool, deadline, stats);
  const CubeKey qs = cubeOf(q.start_id ? rm.tip(*q.start_id) : q.start_point, rm.cubeSize());
  const CubeKey qt = cubeOf(q.goal_point, rm.cubeSize());
  if (std::optional<PlanResult> refused = checkEnds(planner, q, ctx, qs, qt)) return *refused;
  std::optional<CubePath> path = findCubePath(grid, ctx, qs, qt, stats);
  if (!path)
    return noPath(PlanReason::Disconnected,
                  "no chain of adjacent cubes with collision-free configurations joins start and goal");

  // With a goal direction and the start in the goal cube: a start point's layer is the goal layer itself;
  // a start configuration the direction does not accept moves on to the goal layer of the same cube.
  const uint64_t goal_cube = grid.index(qt);
  if (q.goal_direction && path->cubes.size() == 1 && q.start_id && !ctx.accepts(*q.start_id)) path->cubes.push_back(qt);
  const size_t r = path->cubes.size() - 1;
  std::vector<const std::vector<uint32_t>*> layer_ids(r + 1);
  std::vector<uint32_t> start_layer;
  if (q.start_id) start_layer = {*q.start_id};
  layer_ids[0] = q.start_id ? &start_layer : r == 0 ? &ctx.goalConfigs(goal_cube) : &ctx.freeConfigs(grid.index(qs));
  for (size_t i = 1; i <= r; ++i)
    layer_ids[i] = i == r ? &ctx.goalConfigs(goal_cube) : &ctx.freeConfigs(grid.index(path->cubes[i]));
  for (const auto* ids : layer_ids) stats.configs += ids->size();
  ctx.checkDeadline();

  ClearLayeredPath found = searchLayers(planner, q, pool, relax, validity, layer_ids, UINT64_MAX, stats);
  if (found.outcome == ClearLayeredPath::Outcome::Timeout) throw Timeout{};
  if (found.outcome == ClearLayeredPath::Outcome::NoPath) {
    PlanResult none =
        noPath(PlanReason::Disconnected,
               found.edges_rejected > 0 ? "no sequence of configurations along the cube path keeps within max_step "
                                          "with every motion collision-free"
                                        : "no sequence of configurations along the cube path keeps within max_step");
    none.cube_path = path->cubes;
    return none;
  }
  PlanResult res;
  res.status = PlanStatus::Ok;
  res.cost = found.cost;
  res.cube_path = path->cubes;
  res.path = pathOf(rm, found.waypoints);
  res.deadline_hit = found.outcome == ClearLayeredPath::Outcome::Incumbent;
  stats.layers = r + 1;
  return res;
}

// The cheapest single certified motion from the start to a free configuration of the goal cube.
// The direct stage from a start configuration among obstacles: the goal cube's configurations in increasing
// weight from the start (ties to the lower id, as the two-layer search breaks them), each tested free only
// when its turn comes and its motion certified then; the first clear one is the answer. The same answer,
// bound and refusals as the two-layer search over the whole cube purged, without purging all of it.
PlanResult planDirectWalk(const Planner& planner, const PlanQuery& q, const ValidityChecker& validity,
                          uint64_t max_rejections, const CubeKey& qs, const CubeKey& qt, PlanStats& stats) {
  const Roadmap& rm = planner.roadmap();
  const Deadline& deadline = validity.deadline();
  if (rm.configsIn(qt).empty())
    return noPath(PlanReason::GoalOutsideWorkspace, "the goal's cube holds no configuration of the roadmap");
  if (planner.collides(*q.start_id, q.obstacles, q.options.arm_radius))
    return noPath(PlanReason::StartInCollision, "the start configuration touches an obstacle");
  const IdSpan ids = rm.configsIn(qt);
  rm.checkIds(ids, qt);
  const Feature from = planner.feature(*q.start_id, q.options.metric);
  std::vector<std::pair<double, uint32_t>> order;
  for (uint32_t id : ids)
    if (!q.goal_direction || q.goal_direction->accepts(tipTangent(rm.samples().pose(rm.ordinals(id)))))
      order.emplace_back(edgeWeight(from, planner.feature(id, q.options.metric), q.options.metric), id);
  stats.relaxations += order.size();
  if (q.goal_direction && order.empty())
    return noPath(PlanReason::DirectionUnreachable, "no configuration of the goal's cube has its tip tangent within " +
                                                        std::to_string(q.goal_direction->tolerance_deg) +
                                                        " degrees of the goal direction");
  std::sort(order.begin(), order.end());
  const ArmLengths& a = rm.lengths(*q.start_id);
  const PartClearances at_a = validity.partClearances(a);
  PlanResult res;
  res.cube_path = {qs, qt};
  stats.configs = 1;
  for (const auto& [w, id] : order) {
    if (deadline.expired()) throw Timeout{};
    if (planner.collides(id, q.obstacles, q.options.arm_radius)) {
      ++stats.purged;
      continue;
    }
    ++stats.configs;
    if (!(res.lower_bound < INFINITY)) res.lower_bound = w;
    const ArmLengths& b = rm.lengths(id);
    ++stats.edges_checked;
    ++stats.rounds;
    if (validity.isMotionValid(a, b, at_a, validity.partClearances(b))) {
      res.status = PlanStatus::Ok;
      res.cost = w;
      res.path = pathOf(rm, {*q.start_id, id});
      stats.min_clearance = q.options.answer_clearance ? validity.pathClearance({a, b}).min_clearance
                                                       : std::numeric_limits<double>::quiet_NaN();
      stats.layers = 2;
      return res;
    }
    ++stats.edges_rejected;
    if (stats.edges_rejected > max_rejections) {
      res.status = PlanStatus::Failed;
      res.detail = "more than " + std::to_string(max_rejections) + " direct motions to the goal's cube collide";
      return res;
    }
    if (deadline.expired()) throw Timeout{};
  }
  if (stats.configs == 1)
    return noPath(PlanReason::GoalBlocked,
                  q.goal_direction
                      ? "every configuration of the goal's cube within the direction's tolerance touches an obstacle"
                      : "every configuration of the goal's cube touches an obstacle");
  res.status = PlanStatus::Failed;
  res.detail = "no direct motion to the goal's cube is clear and within max_step";
  return res;
}

PlanResult planDirectInner(const Planner& planner, const PlanQuery& q, ThreadPool* pool, LayerRelaxationFn relax,
                           const ValidityChecker& validity, uint64_t max_rejections, PlanStats& stats) {
  const Roadmap& rm = planner.roadmap();
  const Deadline& deadline = validity.deadline();
  const CubeGrid& grid = rm.grid();
  const CubeKey qs = cubeOf(q.start_id ? rm.tip(*q.start_id) : q.start_point, rm.cubeSize());
  const CubeKey qt = cubeOf(q.goal_point, rm.cubeSize());
  if (qs == qt) return planInner(planner, q, pool, relax, validity, stats);  // one layer: the roadmap's answer
  if (q.start_id && !q.obstacles.empty() && !q.options.max_step)
    return planDirectWalk(planner, q, validity, max_rejections, qs, qt, stats);
  QueryContext ctx(planner, q, pool, deadline, stats);
  if (std::optional<PlanResult> refused = checkEnds(planner, q, ctx, qs, qt)) return *refused;
  std::vector<uint32_t> start_layer;
  if (q.start_id) start_layer = {*q.start_id};
  const std::vector<const std::vector<uint32_t>*> layer_ids = {
      q.start_id ? &start_layer : &ctx.freeConfigs(grid.index(qs)), &ctx.goalConfigs(grid.index(qt))};
  for (const auto* ids : layer_ids) stats.configs += ids->size();
  ctx.checkDeadline();
  ClearLayeredPath found = searchLayers(planner, q, pool, relax, validity, layer_ids, max_rejections, stats);
  if (found.outcome == ClearLayeredPath::Outcome::Timeout) throw Timeout{};
  PlanResult res;
  res.lower_bound = found.unconstrained_cost;
  res.cube_path = {qs, qt};
  if (found.outcome == ClearLayeredPath::Outcome::GaveUp) {
    res.status = PlanStatus::Failed;
    res.detail = "more than " + std::to_string(max_rejections) + " direct motions to the goal's cube collide";
    return res;
  }
  if (found.outcome == ClearLayeredPath::Outcome::NoPath) {
    res.status = PlanStatus::Failed;
    res.detail = "no direct motion to the goal's cube is clear and within max_step";
    return res;
  }
  res.status = PlanStatus::Ok;
  res.cost = found.cost;
  res.path = pathOf(rm, found.waypoints);
  res.deadline_hit = found.outcome == ClearLayeredPath::Outcome::Incumbent;
  stats.layers = 2;
  return res;
}

}  // namespace

namespace {

// Runs one of the searches above, timed; a Timeout becomes the answer's status.
template <class Search>
PlanResult timedSearch(const PlanQuery& q, Search&& search) {
  auto t0 = Clock::now();
  PlanStats stats;
  PlanResult res;
  try {
    res = search(stats);
  } catch (const Timeout&) {
    res = PlanResult{};
    res.status = PlanStatus::Timeout;
    res.detail = "the query exceeded its deadline of " + std::to_string(q.options.timeout_ms) + " ms";
  }
  res.stats = stats;
  res.stats.time_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return res;
}

}  // namespace

ValidityChecker Planner::validityOf(const PlanQuery& q, Deadline deadline) const {
  return ValidityChecker(roadmap_->robot(), roadmap_->record().disc, q.obstacles, q.options.arm_radius,
                         std::move(deadline));
}

PlanResult Planner::plan(const PlanQuery& q, Deadline deadline) const { return plan(q, validityOf(q, deadline)); }

PlanResult Planner::plan(const PlanQuery& q, const ValidityChecker& validity) const {
  return timedSearch(q, [&](PlanStats& stats) { return planInner(*this, q, pool_, relax_, validity, stats); });
}

PlanResult Planner::planDirect(const PlanQuery& q, Deadline deadline, uint64_t max_rejections) const {
  return planDirect(q, validityOf(q, deadline), max_rejections);
}

PlanResult Planner::planDirect(const PlanQuery& q, const ValidityChecker& validity, uint64_t max_rejections) const {
  return timedSearch(
      q, [&](PlanStats& stats) { return planDirectInner(*this, q, pool_, relax_, validity, max_rejections, stats); });
}

}  // namespace roadmap
