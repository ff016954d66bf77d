#include "roadmap/refine/refine.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "path_solver.h"
#include "refine_problem.h"

namespace roadmap {

using namespace refine;
using Clock = std::chrono::steady_clock;

const char* refineModeName(RefineMode m) {
  switch (m) {
    case RefineMode::None:
      return "none";
    case RefineMode::Cubes:
      return "cubes";
    case RefineMode::Free:
      return "free";
  }
  return "none";
}

double pathCostOfLengths(const std::vector<ArmLengths>& path, const RobotDescription& robot, Metric metric) {
  double cost = 0;
  for (size_t i = 1; i < path.size(); ++i)
    cost = cost +
           edgeWeight(featureOfLengths(path[i - 1], robot, metric), featureOfLengths(path[i], robot, metric), metric);
  return cost;
}

namespace {

struct Candidate {
  std::vector<ArmLengths> path;  // path[0] is the start
  std::vector<int> seed_index;   // per waypoint, as RefineResult::seed_index
};

// Ellipse, actuator range, (when given) the tip's cube and, for the last waypoint (`last`), the goal
// direction, computed as the planner computes them.
bool waypointValid(const ArmLengths& l, const RefineRequest& rq, const std::optional<CubeKey>& cube,
                   bool last = false) {
  if (!rq.validity->withinActuatorLimits(l)) return false;
  const bool directed = last && rq.end_direction;
  if (!cube && !directed) return true;
  const ArmPose pose = forwardKinematics(l, rq.validity->robot());
  if (cube && cubeOf(pose.tip, rq.disc.cube_size) != *cube) return false;
  return !directed || rq.end_direction->accepts(tipTangent(pose));
}

bool motionClear(const RefineRequest& rq, const ArmLengths& a, const ArmLengths& b) {
  return rq.validity->isMotionValid(a, b);
}

// Greedy shortcutting: from each kept waypoint, on to the farthest later one whose motion is
// clear. Never raises the cost (triangle inequality of the metric). Empty when even the
// original motion of some step is refused (the candidate is then unusable).
std::optional<Candidate> shortcut(const Candidate& c, const RefineRequest& rq) {
  Candidate out;
  out.path.push_back(c.path[0]);
  out.seed_index.push_back(c.seed_index[0]);
  size_t i = 0;
  while (i + 1 < c.path.size()) {
    if (rq.deadline.expired()) return std::nullopt;  // out of time: the candidate is not used
    size_t j = c.path.size() - 1;
    while (j > i && !motionClear(rq, c.path[i], c.path[j])) --j;
    if (j == i) return std::nullopt;
    out.path.push_back(c.path[j]);
    out.seed_index.push_back(c.seed_index[j]);
    i = j;
  }
  return out;
}

// Backs the optimized waypoints off towards the seed (per waypoint, t in {1, 1/2, 1/4, 1/8, 0}
// of the step seed -> optimum) until every waypoint is valid and every motion is clear. At t = 0
// a waypoint is the seed's own, so the loop ends at worst with the (clear) seed.
Candidate backOff(const PathProblem& problem, const Candidate& seed, const std::vector<double>& x_seed,
                  const std::vector<double>& x_opt, const std::vector<std::optional<CubeKey>>& cubes,
                  const RefineRequest& rq, int& rejected, std::vector<char>& refused) {
  const int n = problem.waypoints(), vars = problem.varsPerWaypoint();
  std::vector<int> level(n, 0);  // t = 2^-level, level 4 means t = 0
  constexpr int kSeedLevel = 4;
  Candidate out = seed;
  auto place = [&](int k) {
    for (;; ++level[k]) {
      if (level[k] >= kSeedLevel) {
        level[k] = kSeedLevel;
        out.path[k + 1] = seed.path[k + 1];
        out.seed_index[k + 1] = seed.seed_index[k + 1];
        return;
      }
      const double t = std::ldexp(1.0, -level[k]);
      double xk[kMaxFeatureDims];
      for (int v = 0; v < vars; ++v) xk[v] = x_seed[vars * k + v] + t * (x_opt[vars * k + v] - x_seed[vars * k + v]);
      ArmLengths l = problem.decodeOne(xk);
      if (waypointValid(l, rq, cubes[k], k + 1 == n)) {
        out.path[k + 1] = l;
        out.seed_index[k + 1] = -1;
        return;
      }
    }
  };
  for (int k = 0; k < n; ++k) place(k);
  std::vector<char> known_clear(n, 0);  // motion into waypoint k+1
  for (bool changed = true; changed;) {
    changed = false;
    for (int s = 0; s < n; ++s) {
      if (known_clear[s]) continue;
      const bool seed_motion = level[s] == kSeedLevel && (s == 0 || level[s - 1] == kSeedLevel);
      if (seed_motion || motionClear(rq, out.path[s], out.path[s + 1])) {
        known_clear[s] = 1;
        continue;
      }
      ++rejected;
      refused[s] = 1;
      changed = true;
      for (int k : {s - 1, s}) {
        if (k < 0 || level[k] == kSeedLevel) continue;
        ++level[k];
        place(k);
        known_clear[k] = 0;
        if (k + 1 < n) known_clear[k + 1] = 0;
      }
    }
  }
  return out;
}

struct Outcome {
  Candidate path;
  double cost = INFINITY;
};

// Optimizes one clear, valid candidate; `cubes` per waypoint after the start (nullopt: unconstrained).
Outcome optimize(const Candidate& seed, const std::vector<std::optional<CubeKey>>& cubes, const RefineRequest& rq,
                 RefineResult& res) {
  ProblemSpec spec;
  spec.robot = &rq.validity->robot();
  spec.disc = rq.disc;
  spec.metric = rq.metric;
  spec.start = seed.path[0];
  spec.obstacles = &rq.validity->obstacles();
  spec.arm_radius = rq.validity->armRadius();
  if (rq.end_direction) {
    spec.end_direction = rq.end_direction->unit;
    spec.end_cos_tolerance = rq.end_direction->cos_tolerance;
  }
  for (const auto& c : cubes) {
    if (!c)
      spec.boxes.emplace_back();
    else {
      const double d = rq.disc.cube_size;
      const Eigen::Vector3d lo(c->x * d, c->y * d, c->z * d);
      spec.boxes.push_back(TipBox{lo, lo + Eigen::Vector3d::Constant(d)});
    }
  }
  Outcome best;
  best.path = seed;
  best.cost = pathCostOfLengths(seed.path, rq.validity->robot(), rq.metric);
  // Obstacles often lie away from the path: the first round ignores them. When the certified
  // check refuses a motion, the next round penalizes clearance below a margin, then a wider one.
  const bool obstacles = rq.validity->hasObstacles();
  std::vector<char> refused(cubes.size(), 0);  // per motion into waypoint k + 1, refused in some round
  const double margins[] = {0.0, 0.004, 0.012}, weights[] = {0.0, 1.0, 10.0};
  for (int round = 0; round < (obstacles ? 3 : 1) && !rq.deadline.expired(); ++round) {
    spec.obstacle_margin = margins[round];
    spec.obstacle_weight = weights[round];
    // Penalize only near the motions refused so far (two waypoints either side): elsewhere the
    // unpenalized optimum was clear, and probes cost a kinematics evaluation each.
    spec.probe.assign(refused.size(), 0);
    for (int k = 0; k < static_cast<int>(refused.size()); ++k)
      if (refused[k])
        for (int j = std::max(0, k - 2); j <= std::min<int>(refused.size() - 1, k + 2); ++j) spec.probe[j] = 1;
    const std::unique_ptr<PathProblem> problem = makePathProblem(spec);
    const std::vector<double> x_seed = problem->encode({seed.path.begin() + 1, seed.path.end()});
    std::vector<double> x = x_seed;
    SolveOptions opt;
    opt.deadline = rq.deadline.at();
    SolveReport rep = (rq.solver ? rq.solver : solveNewton)(*problem, x, opt);
    res.evaluations += rep.evaluations;
    const int rejected_before = res.motions_rejected;
    Candidate c = backOff(*problem, seed, x_seed, x, cubes, rq, res.motions_rejected, refused);
    const double cost = pathCostOfLengths(c.path, rq.validity->robot(), rq.metric);
    if (cost < best.cost) best = {c, cost};
    if (res.motions_rejected == rejected_before) break;
  }
  return best;
}

Candidate roadmapCandidate(const RefineRequest& rq) {
  Candidate c;
  c.path = rq.seed;
  for (size_t i = 0; i < rq.seed.size(); ++i) c.seed_index.push_back(static_cast<int>(i));
  return c;
}

Outcome refineCubes(const RefineRequest& rq, RefineResult& res) {
  std::vector<std::optional<CubeKey>> cubes(rq.cube_path.begin() + 1, rq.cube_path.end());
  return optimize(roadmapCandidate(rq), cubes, rq, res);
}

Outcome refineFree(const RefineRequest& rq, RefineResult& res) {
  std::vector<Candidate> seeds{roadmapCandidate(rq)};
  for (const auto& path : rq.extra_seeds) {
    if (path.size() < 2 || !(path[0] == rq.seed[0])) continue;
    bool valid = waypointValid(path.back(), rq, rq.cube_path.back(), true);
    for (size_t i = 1; valid && i + 1 < path.size(); ++i) valid = waypointValid(path[i], rq, std::nullopt);
    if (valid) seeds.push_back({path, std::vector<int>(path.size(), -1)});
  }
  Outcome best;
  for (const Candidate& s : seeds) {
    if (rq.deadline.expired()) break;
    std::optional<Candidate> shortened = shortcut(s, rq);
    if (!shortened) continue;
    std::vector<std::optional<CubeKey>> cubes(shortened->path.size() - 1);
    cubes.back() = rq.cube_path.back();
    Outcome o = optimize(*shortened, cubes, rq, res);
    if (std::optional<Candidate> again = shortcut(o.path, rq))
      o = {*again, pathCostOfLengths(again->path, rq.validity->robot(), rq.metric)};
    if (o.cost < best.cost) best = o;
  }
  return best;
}

}  // namespace

RefineResult refinePath(const RefineRequest& rq) {
  const auto t0 = Clock::now();
  RefineResult res;
  res.waypoints = rq.seed;
  for (size_t i = 0; i < rq.seed.size(); ++i) res.seed_index.push_back(static_cast<int>(i));
  res.seed_cost = res.cost = pathCostOfLengths(rq.seed, rq.validity->robot(), rq.metric);
  if (rq.mode != RefineMode::None && rq.seed.size() >= 2) {
    Outcome o = rq.mode == RefineMode::Cubes ? refineCubes(rq, res) : refineFree(rq, res);
    if (o.cost < res.seed_cost) {
      res.waypoints = o.path.path;
      res.seed_index = o.path.seed_index;
      res.cost = o.cost;
      res.improved = true;
    }
  }
  res.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return res;
}

}  // namespace roadmap
