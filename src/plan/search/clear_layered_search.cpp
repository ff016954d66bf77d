#include "clear_layered_search.h"

#include <algorithm>
#include <limits>
#include <map>
#include <unordered_map>

#include "roadmap/source_blocks.h"

namespace roadmap {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Fewer targets than sources / this: the plain loop over the sources beats building their k-d tree
// (measured on the obstacle cases of roadmap-bench).
constexpr size_t kTreeWorthTargets = 64;
// Motions into one target checked at once after a rejection (then the search goes on lazily).
constexpr int kRepairChecks = 256;

class ClearLayeredSearch {
 public:
  explicit ClearLayeredSearch(ClearLayeredSearchInput in)
      : layers_(*in.layers), points_(std::move(in.points)), rm_(*in.roadmap), validity_(*in.validity),
        control_(in.control), relax_(in.relax), max_rejections_(in.max_rejections), excluded_(layers_.size()), fresh_(layers_.size()),
        cost_(layers_.size()), pred_(layers_.size()) {
    cost_[0].assign(layers_[0]->size(), 0.0);
  }

  ClearLayeredPath run() {
    if (!relaxAll()) return timedOut();
    for (;;) {
      ++out_.rounds;
      std::vector<size_t> path = bestPath();
      if (path.empty()) return out_;  // NoPath
      if (out_.rounds == 1) out_.unconstrained_cost = cost_.back()[path.back()];
      size_t first_changed = checkMotions(path);
      if (out_.edges_rejected > max_rejections_) return gaveUp();
      if (first_changed == layers_.size()) return found(path);
      if (!relaxAgain(first_changed)) return timedOut();
    }
  }

 private:
  bool relaxAll() {
    for (size_t i = 1; i < layers_.size(); ++i) {
      if (control_.deadline.expired()) return false;
      RelaxationOutput r;
      if (!relax(i, points_[i], r)) return false;
      cost_[i] = std::move(r.cost);
      pred_[i] = std::move(r.pred);
      points_[i].order = std::move(r.target_order);  // the next relaxation's source order, sorted once
    }
    return true;
  }

  bool relax(size_t layer, const LayerPoints& targets, RelaxationOutput& r) {
    if (!relax_(points_[layer - 1], cost_[layer - 1], targets, control_, r)) return false;
    out_.relaxations += r.evaluations;
    return true;
  }

  // After new exclusions, only targets that lost their best pair or whose predecessor's cost rose can
  // change (costs only rise). Those are relaxed again, layer by layer.
  bool relaxAgain(size_t first) {
    std::vector<char> rose;  // per configuration of the previous layer: its cost rose this round
    for (size_t i = first; i < layers_.size(); ++i) {
      if (control_.deadline.expired()) return false;
      std::vector<int32_t> affected = std::move(fresh_[i]);
      fresh_[i].clear();
      std::vector<int32_t> rejected = affected;  // targets of the path that lost their motion
      std::sort(rejected.begin(), rejected.end());
      if (!rose.empty())
        for (size_t v = 0; v < pred_[i].size(); ++v)
          if (pred_[i][v] >= 0 && rose[pred_[i][v]]) affected.push_back(static_cast<int32_t>(v));
      std::sort(affected.begin(), affected.end());
      affected.erase(std::unique(affected.begin(), affected.end()), affected.end());
      rose.assign(affected.empty() ? 0 : layers_[i]->size(), 0);
      if (affected.empty()) continue;
      LayerPoints subset;
      for (int32_t v : affected) {
        subset.features.push_back(points_[i].features[v]);
        if (control_.max_step) subset.steps.push_back(points_[i].steps[v]);
      }
      RelaxationOutput r;
      const bool plain = affected.size() * kTreeWorthTargets < points_[i - 1].features.size();
      if (plain) {  // cheaper than building the sources' tree
        r.cost.resize(affected.size());
        r.pred.resize(affected.size());
        for (size_t k = 0; k < affected.size(); ++k) bestSource(i, affected[k], r.cost[k], r.pred[k]);
      } else if (!relax(i, subset, r)) {
        return false;
      }
      for (size_t k = 0; k < affected.size(); ++k) {
        const int32_t v = affected[k];
        if (!plain) excludeFor(i, v, r.cost[k], r.pred[k]);
        if (std::binary_search(rejected.begin(), rejected.end(), v)) repair(i, v, r.cost[k], r.pred[k]);
        rose[v] = r.cost[k] != cost_[i][v];
        if (auto b = blocks_.find(i); rose[v] && b != blocks_.end()) b->second.update(static_cast<uint32_t>(v), r.cost[k]);
        cost_[i][v] = r.cost[k];
        pred_[i][v] = r.pred[k];
      }
    }
    return true;
  }

  // A target whose best source is an excluded pair gets the all-pairs minimum over its other sources.
  void excludeFor(size_t layer, int32_t v, double& cost, int32_t& pred) {
    auto it = excluded_[layer].find(v);
    if (it == excluded_[layer].end() || pred < 0) return;
    if (std::binary_search(it->second.begin(), it->second.end(), pred)) bestSource(layer, v, cost, pred);
  }

  // The all-pairs minimum of cost(u) + w(u, v) over the sources u not excluded for v (ties: lowest u), in the
  // relaxation's vector kernel (bit-identical weights).
  void bestSource(size_t layer, int32_t v, double& cost, int32_t& pred) {
    static const std::vector<int32_t> kNone;
    auto it = excluded_[layer].find(v);
    const std::vector<int32_t>& excluded = it == excluded_[layer].end() ? kNone : it->second;
    const LayerPoints& src = points_[layer - 1];
    const std::vector<double>& c = cost_[layer - 1];
    const size_t n = src.features.size();
    cost = kInf;
    pred = -1;
    auto consider = [&](size_t u, double w) {
      if (w < cost && !std::binary_search(excluded.begin(), excluded.end(), static_cast<int32_t>(u))) {
        cost = w;
        pred = static_cast<int32_t>(u);
      }
    };
    if (control_.max_step) {
      const GridSteps& ts = points_[layer].steps[v];
      for (size_t u = 0; u < n; ++u)
        if (c[u] < kInf && withinSteps(src.steps[u], ts, *control_.max_step))
          consider(u, c[u] + edgeWeight(src.features[u], points_[layer].features[v], control_.metric));
      out_.relaxations += n;
      return;
    }
    out_.relaxations += blocks(layer - 1).best(points_[layer].features[v], excluded, cost, pred);
  }

  // A layer's sources for bestSource, built at the first need and kept up to date as costs rise.
  const SourceBlocks& blocks(size_t layer) {
    auto it = blocks_.find(layer);
    if (it == blocks_.end()) it = blocks_.emplace(layer, SourceBlocks(points_[layer], cost_[layer], control_.metric)).first;
    return it->second;
  }

  // Index per layer of the cheapest path (ties: the lowest index of the last layer); empty if none.
  std::vector<size_t> bestPath() const {
    const std::vector<double>& last = cost_.back();
    size_t best = 0;
    for (size_t k = 1; k < last.size(); ++k)
      if (last[k] < last[best]) best = k;
    if (last.empty() || !(last[best] < kInf)) return {};
    std::vector<size_t> path(layers_.size());
    path.back() = best;
    for (size_t i = layers_.size() - 1; i > 0; --i) path[i - 1] = static_cast<size_t>(pred_[i][path[i]]);
    return path;
  }

  // Checks the path's motions not seen before; returns the first layer given a new exclusion (or the count).
  size_t checkMotions(const std::vector<size_t>& path) {
    size_t first = layers_.size();
    if (!validity_.hasObstacles()) return first;
    for (size_t i = 1; i < layers_.size(); ++i) {
      const auto u = static_cast<int32_t>(path[i - 1]), v = static_cast<int32_t>(path[i]);
      if (motionClear(i, u, v)) continue;
      fresh_[i].push_back(v);
      first = std::min(first, i);
    }
    return first;
  }

  // Whether the motion from source u (layer i - 1) to target v (layer i) is certified clear, each pair
  // checked once; a pair that is not is excluded for v from then on.
  bool motionClear(size_t i, int32_t u, int32_t v) {
    const uint32_t from = (*layers_[i - 1])[u], to = (*layers_[i])[v];
    auto [it, fresh] = verdicts_.try_emplace({from, to}, true);
    if (!fresh) return it->second;
    ++out_.edges_checked;
    it->second = validity_.isMotionValid(rm_.lengths(from), rm_.lengths(to));
    if (!it->second) {
      ++out_.edges_rejected;
      auto& sources = excluded_[i][v];
      sources.insert(std::upper_bound(sources.begin(), sources.end(), u), u);
    }
    return it->second;
  }

  // A target of the path whose motion was just rejected: its next best sources are checked at once,
  // until one is clear (at most kRepairChecks), so that a run of rejections into one target costs one
  // round of relaxation, not one round each. Only pairs that are not clear are excluded: the answer
  // stays the optimum over clear pairs.
  void repair(size_t i, int32_t v, double& cost, int32_t& pred) {
    for (int n = 0; n < kRepairChecks && pred >= 0 && out_.edges_rejected <= max_rejections_ && !motionClear(i, pred, v);
         ++n) {
      if (control_.deadline.expired()) return;
      bestSource(i, v, cost, pred);
    }
  }

  ClearLayeredPath found(const std::vector<size_t>& path) {
    out_.outcome = ClearLayeredPath::Outcome::Found;
    out_.cost = cost_.back()[path.back()];
    out_.waypoints.resize(path.size());
    for (size_t i = 0; i < path.size(); ++i) out_.waypoints[i] = (*layers_[i])[path[i]];
    if (validity_.hasObstacles()) {
      std::vector<ArmLengths> lengths;
      for (uint32_t id : out_.waypoints) lengths.push_back(rm_.lengths(id));
      out_.min_clearance = validity_.pathClearance(lengths).min_clearance;
    }
    return out_;
  }

  ClearLayeredPath timedOut() {
    out_.outcome = ClearLayeredPath::Outcome::Timeout;
    return out_;
  }

  ClearLayeredPath gaveUp() {
    out_.outcome = ClearLayeredPath::Outcome::GaveUp;
    return out_;
  }

  const std::vector<const std::vector<uint32_t>*>& layers_;
  std::vector<LayerPoints> points_;
  const Roadmap& rm_;
  const ValidityChecker& validity_;
  RelaxationControl control_;
  LayerRelaxationFn relax_;
  uint64_t max_rejections_;
  // Per layer: target index -> sorted source indices whose motion to it is not clear.
  std::vector<std::unordered_map<int32_t, std::vector<int32_t>>> excluded_;
  std::vector<std::vector<int32_t>> fresh_;
  std::unordered_map<size_t, SourceBlocks> blocks_;  // per layer whose targets needed a best source
  std::map<std::pair<uint32_t, uint32_t>, bool> verdicts_;
  std::vector<std::vector<double>> cost_;
  std::vector<std::vector<int32_t>> pred_;
  ClearLayeredPath out_;
};

}  // namespace

ClearLayeredPath searchClearLayeredPath(ClearLayeredSearchInput input) {
  return ClearLayeredSearch(std::move(input)).run();
}

}  // namespace roadmap
