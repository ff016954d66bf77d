#include "roadmap/sampling/rrt_connect.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "roadmap/motion/motion_check.h"

namespace roadmap {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct SplitMix64 {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
};

uint64_t bitsOf(double x) {
  uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

struct Node {
  ArmLengths q;
  Feature f;
  PartClearances clearances;
  int parent;                  // -1 at a root
  std::optional<uint32_t> id;  // the roadmap configuration, when the node is one
};

struct Tree {
  std::vector<Node> nodes;
  int nearest(const Feature& f, Metric metric) const {
    int best = 0;
    double d = kInf;
    for (size_t i = 0; i < nodes.size(); ++i) {
      const double w = edgeWeight(nodes[i].f, f, metric);
      if (w < d) d = w, best = static_cast<int>(i);
    }
    return best;
  }
};

struct Timeout {};

class RrtConnect {
 public:
  RrtConnect(const Planner& planner, const PlanQuery& q, const ValidityChecker& validity, const SamplingOptions& opt)
      : planner_(planner), rm_(planner.roadmap()), q_(q), validity_(validity), opt_(opt) {
    const Discretization& disc = rm_.record().disc;
    for (const SectionSampling& section : disc.sections)
      step_ = std::max(step_, opt.range * (section.length_max - section.length_min));
    const Eigen::Vector3d& g = q.goal_point;
    rng_.state = (uint64_t{*q.start_id} << 32) ^ bitsOf(g.x()) ^ (bitsOf(g.y()) * 3) ^ (bitsOf(g.z()) * 7);
  }

  PlanResult run() {
    PlanResult res;
    res.status = PlanStatus::Failed;
    const CubeKey goal_cube = cubeOf(q_.goal_point, rm_.cubeSize());
    checkDeadline();
    if (!validity_.isValid(rm_.lengths(*q_.start_id))) {
      res.detail = "the start configuration touches an obstacle";
      return res;
    }
    trees_[0].nodes.push_back(node(rm_.lengths(*q_.start_id), -1, q_.start_id));
    if (!seedGoalTree(goal_cube)) {
      res.detail = "no free configuration of the goal's cube to sample towards";
      return res;
    }
    std::vector<Node> path = grow();
    if (path.empty()) {
      res.detail = "no certified path within " + std::to_string(opt_.max_checks) + " sampled motions";
      return res;
    }
    shortcut(path);
    return answer(path, goal_cube);
  }

  uint64_t checks() const { return checks_; }

 private:
  // RRT-Connect within the budget: the path from the start to a goal root, or nothing.
  std::vector<Node> grow() {
    const uint64_t count = rm_.configurationCount();
    for (int side = 0; checks_ < opt_.max_checks; side ^= 1) {
      Tree& a = trees_[side];
      Tree& b = trees_[side ^ 1];
      std::optional<uint32_t> sample_id;
      ArmLengths sample;
      if (!nearTheSegment(&sample)) {
        sample_id = static_cast<uint32_t>(rng_.next() % count);
        sample = rm_.lengths(*sample_id);
      }
      const int added = extend(a, sample, sample_id);
      if (added < 0) continue;
      const int reached = connect(b, a.nodes[added].q);
      if (reached < 0) continue;
      return side == 0 ? join(added, reached) : join(reached, added);
    }
    return {};
  }

  double costOf(const std::vector<Node>& path) const {
    double c = 0;
    for (size_t i = 1; i < path.size(); ++i) c += edgeWeight(path[i - 1].f, path[i].f, q_.options.metric);
    return c;
  }

  Node node(const ArmLengths& q, int parent, std::optional<uint32_t> id) const {
    return {q, featureOfLengths(q, rm_.robot(), q_.options.metric), validity_.partClearances(q), parent, id};
  }

  void checkDeadline() const {
    if (validity_.deadline().expired()) throw Timeout{};
  }

  double unit() { return static_cast<double>(rng_.next() >> 11) * 0x1.0p-53; }

  // With probability opt_.segment_bias: a point within opt_.segment_spread of each actuator's range
  // around the segment from the start to the nearest goal root (the straight motion the direct stage found
  // blocked), so that the paths found keep near it; false (a roadmap configuration instead) when the point
  // falls outside the actuator limits.
  bool nearTheSegment(ArmLengths* q) {
    if (!(unit() < opt_.segment_bias)) return false;
    const Discretization& disc = rm_.record().disc;
    const ArmLengths& s = trees_[0].nodes[0].q;
    const ArmLengths& g = trees_[1].nodes[0].q;
    const double t = unit();
    *q = interpolateLengths(s, g, t);
    for (int j = 0; j < q->size(); ++j) {
      const double width = disc.sections[j].length_max - disc.sections[j].length_min;
      for (int k = 0; k < 2; ++k) (*q)[j][k] += (2 * unit() - 1) * opt_.segment_spread * width;
    }
    return validity_.withinActuatorLimits(*q);
  }

  // The goal cube's free configurations nearest to the start, as roots of the goal tree.
  bool seedGoalTree(const CubeKey& goal_cube) {
    const IdSpan ids = rm_.configsIn(goal_cube);
    rm_.checkIds(ids, goal_cube);
    const Feature from = trees_[0].nodes[0].f;
    std::vector<std::pair<double, uint32_t>> order;
    for (uint32_t id : ids)
      if (!q_.goal_direction || q_.goal_direction->accepts(tipTangent(rm_.pose(id))))
        order.emplace_back(edgeWeight(from, planner_.feature(id, q_.options.metric), q_.options.metric), id);
    std::sort(order.begin(), order.end());
    for (const auto& [w, id] : order) {
      if (static_cast<int>(trees_[1].nodes.size()) >= opt_.goal_roots) break;
      checkDeadline();
      if (planner_.collides(id, q_.obstacles, q_.options.arm_radius)) continue;
      trees_[1].nodes.push_back(node(rm_.lengths(id), -1, id));
    }
    return !trees_[1].nodes.empty();
  }

  // One step of at most step_ (the largest actuator change) from the tree's nearest node towards `to`.
  ArmLengths steer(const ArmLengths& from, const ArmLengths& to, bool* whole) const {
    double longest = 0;
    for (int j = 0; j < from.size(); ++j)
      for (int k = 0; k < 2; ++k) longest = std::max(longest, std::abs(to[j][k] - from[j][k]));
    *whole = longest <= step_;
    return *whole ? to : interpolateLengths(from, to, step_ / longest);
  }

  // The tree grown by one step towards `to`: the new node's index, or -1 when the step is not certified.
  int extend(Tree& tree, const ArmLengths& to, std::optional<uint32_t> to_id) {
    checkDeadline();
    const int near = tree.nearest(featureOfLengths(to, rm_.robot(), q_.options.metric), q_.options.metric);
    bool whole = false;
    const ArmLengths next = steer(tree.nodes[near].q, to, &whole);
    return tryAdd(tree, near, next, whole ? to_id : std::nullopt);
  }

  // Every attempt counts against the budget, a configuration refused before its motion included.
  int tryAdd(Tree& tree, int parent, const ArmLengths& q, std::optional<uint32_t> id) {
    ++checks_;
    if (!validity_.isValid(q)) return -1;
    Node n = node(q, parent, id);
    if (!validity_.isMotionValid(tree.nodes[parent].q, q, tree.nodes[parent].clearances, n.clearances)) return -1;
    tree.nodes.push_back(n);
    return static_cast<int>(tree.nodes.size()) - 1;
  }

  // Steps from the tree's nearest node until `to` is reached (its index) or a step is refused (-1).
  int connect(Tree& tree, const ArmLengths& to) {
    int at = tree.nearest(featureOfLengths(to, rm_.robot(), q_.options.metric), q_.options.metric);
    while (checks_ < opt_.max_checks) {
      checkDeadline();
      bool whole = false;
      const ArmLengths next = steer(tree.nodes[at].q, to, &whole);
      at = tryAdd(tree, at, next, std::nullopt);
      if (at < 0) return -1;
      if (whole) return at;
    }
    return -1;
  }

  // The path from the start tree's root through node s (start tree) and node g (goal tree) to a goal root.
  std::vector<Node> join(int s, int g) const {
    std::vector<Node> path;
    for (int i = s; i >= 0; i = trees_[0].nodes[i].parent) path.push_back(trees_[0].nodes[i]);
    std::reverse(path.begin(), path.end());
    // Node g is the same configuration as node s: the goal tree's walk starts from its parent.
    for (int i = trees_[1].nodes[g].parent; i >= 0; i = trees_[1].nodes[i].parent) path.push_back(trees_[1].nodes[i]);
    return path;
  }

  // Greedy shortcuts: from each kept waypoint, the farthest later one a certified motion reaches.
  void shortcut(std::vector<Node>& path) {
    std::vector<Node> out{path.front()};
    size_t i = 0;
    while (i + 1 < path.size()) {
      size_t next = i + 1;
      // Past the deadline the path found stands as it is (every motion of it is certified).
      for (size_t j = path.size() - 1; j > i + 1 && checks_ < opt_.max_checks && !validity_.deadline().expired(); --j) {
        ++checks_;
        if (validity_.isMotionValid(path[i].q, path[j].q, path[i].clearances, path[j].clearances)) {
          next = j;
          break;
        }
      }
      out.push_back(path[next]);
      i = next;
    }
    path = std::move(out);
  }

  PlanResult answer(const std::vector<Node>& path, const CubeKey& goal_cube) const {
    PlanResult res;
    res.status = PlanStatus::Ok;
    res.cost = costOf(path);
    for (const Node& n : path) {
      res.path.waypoints.push_back({n.q, n.id});
      res.cube_path.push_back(cubeOf(forwardKinematics(n.q, rm_.robot()).tip, rm_.cubeSize()));
    }
    res.cube_path.back() = goal_cube;
    res.stats.layers = path.size();
    res.stats.edges_checked = checks_;
    res.stats.min_clearance = std::numeric_limits<double>::quiet_NaN();
    return res;
  }

  const Planner& planner_;
  const Roadmap& rm_;
  const PlanQuery& q_;
  const ValidityChecker& validity_;
  SamplingOptions opt_;
  double step_ = 0;
  SplitMix64 rng_{0};
  Tree trees_[2];
  uint64_t checks_ = 0;
};

}  // namespace

PlanResult planSampled(const Planner& planner, const PlanQuery& q, const ValidityChecker& validity,
                       const SamplingOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult res;
  RrtConnect search(planner, q, validity, options);
  try {
    res = search.run();
  } catch (const Timeout&) {
    res = PlanResult{};
    res.status = PlanStatus::Timeout;
    res.detail = "the query exceeded its deadline of " + std::to_string(q.options.timeout_ms) + " ms";
  }
  res.stats.edges_checked = search.checks();
  res.stats.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace roadmap
