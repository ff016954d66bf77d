#include "plan/clear_layered_search.h"

#include <algorithm>
#include <limits>
#include <map>
#include <unordered_map>

#include "roadmap/motion_check.h"

namespace roadmap {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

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

class ClearLayeredSearch {
 public:
  ClearLayeredSearch(const Planner& planner, const std::vector<const std::vector<uint32_t>*>& layers,
                     const PlanQuery& q, ThreadPool* pool, std::chrono::steady_clock::time_point deadline)
      : planner_(planner), layers_(layers), q_(q), excluded_(layers.size()), cost_(layers.size()),
        pred_(layers.size()) {
    control_.metric = q.options.metric;
    control_.max_step = q.options.max_step;
    control_.pool = pool;
    control_.deadline = deadline;
    points_.reserve(layers.size());
    for (const auto* ids : layers) points_.push_back(pointsOf(planner, *ids, q.options));
    cost_[0].assign(layers[0]->size(), 0.0);
  }

  ClearLayeredPath run() {
    size_t first_changed = 1;
    for (;;) {
      if (!relaxFrom(first_changed)) return timedOut();
      ++out_.rounds;
      std::vector<size_t> path = bestPath();
      if (path.empty()) return out_;  // NoPath
      first_changed = checkMotions(path);
      if (first_changed < layers_.size()) continue;
      return found(path);
    }
  }

 private:
  bool relaxFrom(size_t first) {
    for (size_t i = first; i < layers_.size(); ++i) {
      if (std::chrono::steady_clock::now() > control_.deadline) return false;
      RelaxationOutput r;
      if (q_.options.reference_relaxation) {
        relaxLayerAllPairs(points_[i - 1], cost_[i - 1], points_[i], control_, r);
      } else if (!relaxLayer(points_[i - 1], cost_[i - 1], points_[i], control_, r)) {
        return false;
      }
      out_.relaxations += r.evaluations;
      applyExclusions(i, r);
      cost_[i] = std::move(r.cost);
      pred_[i] = std::move(r.pred);
    }
    return true;
  }

  // A target whose best source is an excluded pair gets the all-pairs minimum over its other sources.
  void applyExclusions(size_t layer, RelaxationOutput& r) {
    const LayerPoints& src = points_[layer - 1];
    const LayerPoints& dst = points_[layer];
    for (const auto& [v, sources] : excluded_[layer]) {
      if (r.pred[v] < 0 || !std::binary_search(sources.begin(), sources.end(), r.pred[v])) continue;
      r.cost[v] = kInf;
      r.pred[v] = -1;
      for (size_t u = 0; u < src.features.size(); ++u) {
        if (!(cost_[layer - 1][u] < kInf) || std::binary_search(sources.begin(), sources.end(), int32_t(u))) continue;
        if (control_.max_step && !withinSteps(src.steps[u], dst.steps[v], *control_.max_step)) continue;
        double w = cost_[layer - 1][u] + edgeWeight(src.features[u], dst.features[v], control_.metric);
        ++out_.relaxations;
        if (w < r.cost[v]) {
          r.cost[v] = w;
          r.pred[v] = static_cast<int32_t>(u);
        }
      }
    }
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
    if (q_.obstacles.empty()) return first;
    const Roadmap& rm = planner_.roadmap();
    for (size_t i = 1; i < layers_.size(); ++i) {
      uint32_t from = (*layers_[i - 1])[path[i - 1]], to = (*layers_[i])[path[i]];
      auto [it, fresh] = verdicts_.try_emplace({from, to}, true);
      if (!fresh) continue;  // checked and clear: a rejected pair is excluded and never returns
      ++out_.edges_checked;
      it->second = certifyMotion(rm.lengths(from), rm.lengths(to), rm.robot(), q_.obstacles, q_.options.arm_radius).clear;
      if (it->second) continue;
      ++out_.edges_rejected;
      auto& sources = excluded_[i][static_cast<int32_t>(path[i])];
      sources.insert(std::upper_bound(sources.begin(), sources.end(), int32_t(path[i - 1])), int32_t(path[i - 1]));
      first = std::min(first, i);
    }
    return first;
  }

  ClearLayeredPath found(const std::vector<size_t>& path) {
    out_.outcome = ClearLayeredPath::Outcome::Found;
    out_.cost = cost_.back()[path.back()];
    out_.waypoints.resize(path.size());
    for (size_t i = 0; i < path.size(); ++i) out_.waypoints[i] = (*layers_[i])[path[i]];
    if (!q_.obstacles.empty()) {
      const Roadmap& rm = planner_.roadmap();
      std::vector<ArmLengths> lengths;
      for (uint32_t id : out_.waypoints) lengths.push_back(rm.lengths(id));
      out_.min_clearance = checkPath(lengths, rm.robot(), q_.obstacles, q_.options.arm_radius).min_clearance;
    }
    return out_;
  }

  ClearLayeredPath timedOut() {
    out_.outcome = ClearLayeredPath::Outcome::Timeout;
    return out_;
  }

  const Planner& planner_;
  const std::vector<const std::vector<uint32_t>*>& layers_;
  const PlanQuery& q_;
  RelaxationControl control_;
  std::vector<LayerPoints> points_;
  // Per layer: target index -> sorted source indices whose motion to it is not clear.
  std::vector<std::unordered_map<int32_t, std::vector<int32_t>>> excluded_;
  std::map<std::pair<uint32_t, uint32_t>, bool> verdicts_;
  std::vector<std::vector<double>> cost_;
  std::vector<std::vector<int32_t>> pred_;
  ClearLayeredPath out_;
};

}  // namespace

ClearLayeredPath searchClearLayeredPath(const Planner& planner, const std::vector<const std::vector<uint32_t>*>& layers,
                                        const PlanQuery& query, ThreadPool* pool,
                                        std::chrono::steady_clock::time_point deadline) {
  return ClearLayeredSearch(planner, layers, query, pool, deadline).run();
}

}  // namespace roadmap
