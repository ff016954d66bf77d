#include "clear_layered_search.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <queue>
#include <unordered_map>
#include <unordered_set>

#include "roadmap/relax/source_blocks.h"

namespace roadmap {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Fewer targets than sources / this: the plain loop over the sources beats building their k-d tree
// (measured on the obstacle cases of roadmap-bench).
constexpr size_t kTreeWorthTargets = 64;
// Refusals into one layer beyond which every target relaxed again there is certified at once (measured on the
// slowest obstacle cases of roadmap-bench: 64 tripled the checks of some, 8192 lost most of the gain on others).
constexpr uint64_t kHotLayerRefusals = 1024;
// The backward search for a certified complete path: from which round, and how many motions one search may
// visit.
constexpr uint64_t kChainFromRound = 1;
// From round kChainFromRound on, the refusals the backward search finds are handed to the lazy rounds at once: on the
// slowest cases that is what lets an incumbent form; earlier, on cases that would soon converge, it multiplied
// their motion checks (roadmap-bench, obstacle set).
constexpr uint64_t kSteeringChainRound = 32;
constexpr uint64_t kChainMinMotions = 1000, kChainMotions = 100000;

bool powerOfTwo(uint64_t n) { return n != 0 && (n & (n - 1)) == 0; }

class ClearLayeredSearch {
 public:
  explicit ClearLayeredSearch(ClearLayeredSearchInput in)
      : layers_(*in.layers),
        points_(std::move(in.points)),
        rm_(*in.roadmap),
        validity_(*in.validity),
        control_(in.control),
        relax_(in.relax),
        max_rejections_(in.max_rejections),
        incumbent_after_checks_(in.incumbent_after_checks),
        incumbent_after_relaxations_(in.incumbent_after_relaxations),
        motion_us_(in.motion_us),
        answer_clearance_(in.answer_clearance),
        verdicts_(layers_.size()),
        clear_(layers_.size()),
        fresh_(layers_.size()),
        refused_in_(layers_.size(), 0),
        ends_(layers_.size()),
        cost_(layers_.size()),
        pred_(layers_.size()) {
    cost_[0].assign(layers_[0]->size(), 0.0);
  }

  ClearLayeredPath run() {
    if (!relaxAll() || !relaxToGo()) return atDeadline();
    for (;;) {
      ++out_.rounds;
      std::vector<size_t> path = bestPath();
      if (path.empty()) return out_;  // NoPath
      if (out_.rounds == 1) out_.unconstrained_cost = cost_.back()[path.back()];
      size_t first_changed = checkMotions(path);
      if (out_.edges_rejected > max_rejections_) return gaveUp();
      if (first_changed == layers_.size()) return found(path);
      // An incumbent early, and again as the rounds double: the path certified from its end backwards, within a
      // budget of half the motions checked so far (at least kChainMinMotions). With two layers every certified
      // motion is already a complete path.
      if (layers_.size() > 2 && out_.rounds >= kChainFromRound && powerOfTwo(out_.rounds)) {
        first_changed = std::min(first_changed, certifyBackwards(path));
        updateIncumbent();
      } else if (!togo_.empty() && clearPairs() > 2 * incumbent_pairs_) {
        updateIncumbent();
      }
      if (out_.edges_rejected > max_rejections_) return gaveUp();
      if (overBudget()) {  // past the work budget: the incumbent, sought every round until there is one
        double cost;
        if (incumbent(cost).empty() && layers_.size() > 2 && !powerOfTwo(out_.rounds))
          first_changed = std::min(first_changed, certifyBackwards(path));
        if (!incumbent(cost).empty()) return atDeadline();
      }
      if (control_.deadline.expired() || !relaxAgain(first_changed)) return atDeadline();
    }
  }

 private:
  bool overBudget() const {
    return out_.edges_checked >= incumbent_after_checks_ || out_.relaxations >= incumbent_after_relaxations_;
  }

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

  // Per layer, a lower bound of the cost from each configuration to the last layer: the layered optimum
  // backwards without obstacles (the weights are symmetric; excluding pairs only raises costs). Not with
  // max_step, whose pairs the bound would have to keep too.
  bool relaxToGo() {
    if (control_.max_step || !validity_.hasObstacles() || layers_.size() < 3) return true;
    togo_.resize(layers_.size());
    togo_.back().assign(layers_.back()->size(), 0.0);
    for (size_t i = layers_.size() - 1; i > 1; --i) {
      if (control_.deadline.expired()) return false;
      RelaxationOutput r;
      if (!relax_(points_[i], togo_[i], points_[i - 1], control_, r)) return false;
      out_.relaxations += r.evaluations;
      togo_[i - 1] = std::move(r.cost);
    }
    return true;
  }

  // Whether every path through v (layer i) reached at `total` costs more than a certified complete path:
  // then v's motions need not be certified (its cost stays a lower bound, above the incumbent's).
  bool beyondIncumbent(size_t i, int32_t v, double total) const {
    return i < togo_.size() && !togo_[i].empty() && total + togo_[i][v] > incumbent_cost_ * (1 + 1e-9) + 1e-12;
  }

  // The cheapest complete certified path so far bounds which motions are worth certifying.
  void updateIncumbent() {
    if (togo_.empty()) return;
    double cost = kInf;
    if (!incumbent(cost).empty()) incumbent_cost_ = std::min(incumbent_cost_, cost);
    incumbent_pairs_ = clearPairs();
  }

  size_t clearPairs() const {
    size_t n = 0;
    for (const auto& c : clear_) n += c.size();
    return n;
  }

  bool relax(size_t layer, const LayerPoints& targets, RelaxationOutput& r) {
    if (!relax_(points_[layer - 1], cost_[layer - 1], targets, control_, r)) return false;
    out_.relaxations += r.evaluations;
    return true;
  }

  // After new exclusions, only targets that lost their best pair or whose predecessor's cost rose can
  // change (costs only rise). Those are relaxed again, layer by layer; a target whose motion was refused
  // gets its cheapest clear source at once (repair).
  bool relaxAgain(size_t first) {
    std::vector<char> rose;  // per configuration of the previous layer: its cost rose in the current relaxation
    for (size_t i = first; i < layers_.size(); ++i) {
      if (control_.deadline.expired()) return false;
      std::vector<int32_t> affected = std::move(fresh_[i]);
      fresh_[i].clear();
      std::vector<int32_t> rejected = affected;  // targets that lost a motion
      std::sort(rejected.begin(), rejected.end());
      if (!rose.empty())
        for (size_t v = 0; v < pred_[i].size(); ++v)
          if (pred_[i][v] >= 0 && rose[pred_[i][v]]) affected.push_back(static_cast<int32_t>(v));
      std::sort(affected.begin(), affected.end());
      affected.erase(std::unique(affected.begin(), affected.end()), affected.end());
      rose.assign(affected.empty() ? 0 : layers_[i]->size(), 0);
      if (affected.empty()) continue;
      RelaxationOutput r;
      r.cost.resize(affected.size());
      r.pred.resize(affected.size());
      const bool plain = affected.size() * kTreeWorthTargets < points_[i - 1].features.size();
      if (plain) {  // cheaper than building the sources' tree
        for (size_t k = 0; k < affected.size(); ++k)
          if (!std::binary_search(rejected.begin(), rejected.end(), affected[k]))
            bestSource(i, affected[k], r.cost[k], r.pred[k]);
      } else {
        LayerPoints subset;
        for (int32_t v : affected) {
          subset.features.push_back(points_[i].features[v]);
          if (control_.max_step) subset.steps.push_back(points_[i].steps[v]);
        }
        if (!relax(i, subset, r)) return false;
        for (size_t k = 0; k < affected.size(); ++k) excludeFor(i, affected[k], r.cost[k], r.pred[k]);
      }
      // In a layer where refusals have piled up (beside a large obstacle), every target relaxed again gets its
      // cheapest clear source now: one round certifies the layer's changes instead of one round per refusal.
      const bool hot = refused_in_[i] >= kHotLayerRefusals;
      for (size_t k = 0; k < affected.size(); ++k) {
        const int32_t v = affected[k];
        if (hot || std::binary_search(rejected.begin(), rejected.end(), v)) cheapestClear(i, v, r.cost[k], r.pred[k]);
        rose[v] = r.cost[k] != cost_[i][v];
        if (auto b = blocks_.find(i); rose[v] && b != blocks_.end())
          b->second.update(static_cast<uint32_t>(v), r.cost[k]);
        cost_[i][v] = r.cost[k];
        pred_[i][v] = r.pred[k];
      }
    }
    return true;
  }

  // A target whose best source is an excluded pair gets the all-pairs minimum over its other sources.
  void excludeFor(size_t layer, int32_t v, double& cost, int32_t& pred) {
    if (pred >= 0 && refused(layer, pred, v)) bestSource(layer, v, cost, pred);
  }

  // The sources known not clear for v, sorted.
  const std::vector<int32_t>& excludedFor(size_t layer, int32_t v) const {
    static const std::vector<int32_t> kNone;
    auto it = excluded_.find(key(layer, v));
    return it == excluded_.end() ? kNone : it->second;
  }

  // The all-pairs minimum of cost(u) + w(u, v) over the sources u not excluded for v (ties: lowest u), in the
  // relaxation's vector kernel (bit-identical weights).
  void bestSource(size_t layer, int32_t v, double& cost, int32_t& pred) {
    const std::vector<int32_t>& excluded = excludedFor(layer, v);
    const LayerPoints& src = points_[layer - 1];
    const std::vector<double>& c = cost_[layer - 1];
    const size_t n = src.features.size();
    cost = kInf;
    pred = -1;
    if (control_.max_step) {
      const GridSteps& ts = points_[layer].steps[v];
      for (size_t u = 0; u < n; ++u)
        if (c[u] < kInf && withinSteps(src.steps[u], ts, *control_.max_step)) {
          const double w = c[u] + edgeWeight(src.features[u], points_[layer].features[v], control_.metric);
          if (w < cost && !std::binary_search(excluded.begin(), excluded.end(), static_cast<int32_t>(u))) {
            cost = w;
            pred = static_cast<int32_t>(u);
          }
        }
      out_.relaxations += n;
      return;
    }
    out_.relaxations += blocks(layer - 1).best(points_[layer].features[v], excluded, cost, pred);
  }

  // The sources of v (layer i) in increasing cost(u) + w(u, v), ties to the lowest u, to `visit` until it
  // returns false. With max_step only the sources within it.
  template <class Visit>
  void walkSources(size_t i, int32_t v, Visit&& visit) {
    const Feature& t = points_[i].features[v];
    if (control_.max_step) {
      const LayerPoints& src = points_[i - 1];
      const std::vector<double>& c = cost_[i - 1];
      std::vector<std::pair<double, int32_t>> order;
      for (size_t u = 0; u < src.features.size(); ++u)
        if (c[u] < kInf && withinSteps(src.steps[u], points_[i].steps[v], *control_.max_step))
          order.emplace_back(c[u] + edgeWeight(src.features[u], t, control_.metric), static_cast<int32_t>(u));
      out_.relaxations += src.features.size();
      std::sort(order.begin(), order.end());
      for (const auto& [total, u] : order)
        if (!visit(total, u)) return;
      return;
    }
    SourceBlocks::Ordered order(blocks(i - 1), t);
    double total;
    int32_t u;
    while (order.next(total, u) && visit(total, u)) {}
    out_.relaxations += order.evaluations();
  }

  // v's cheapest source whose motion is certified clear (cost, pred; +inf and -1 when none): the sources are
  // checked in increasing total until one is clear, so that a run of refusals into one target costs one
  // round of relaxation, not one round each. Only pairs that are not clear are excluded: the answer stays
  // the optimum over clear pairs. Past the deadline or the rejection limit, the cheapest source not known
  // to collide (a lower bound, as the lazy search keeps). Returns whether v's source is certified.
  bool cheapestClear(size_t i, int32_t v, double& cost, int32_t& pred) {
    bool certified = true;
    cost = kInf;
    pred = -1;
    walkSources(i, v, [&](double total, int32_t u) {
      if (refused(i, u, v)) return true;
      if (beyondIncumbent(i, v, total)) {  // a lower bound, left uncertified: no cheaper path passes here
        cost = total;
        pred = u;
        certified = false;
        return false;
      }
      const bool stop = control_.deadline.expired() || out_.edges_rejected > max_rejections_;
      if (stop || motionClear(i, u, v)) {
        cost = total;
        pred = u;
        certified = !stop;
        return false;
      }
      return true;
    });
    return certified;
  }

  // A certified complete path, searched from the path's end backwards: depth first, each configuration's
  // sources in increasing total, the first clear one followed (a dead end backs up to the next), within a
  // budget of motions. The motions it certifies join the verdicts (see incumbent()); from kSteeringChainRound
  // on, the targets it found a refusal for are relaxed again by the next round (before, the refusals only
  // raise costs when the rounds meet them: a cost below the optimum over the pairs not refused stays a lower
  // bound, which is all that exactness needs). Returns the first layer given a new exclusion.
  size_t certifyBackwards(const std::vector<size_t>& path) {
    chain_budget_ = std::min(kChainMotions, std::max(kChainMinMotions, out_.edges_checked / 2));
    chain_first_ = layers_.size();
    steer_ = out_.rounds >= kSteeringChainRound;
    dead_.clear();
    chain_active_ = true;
    chainBack(layers_.size() - 1, static_cast<int32_t>(path.back()));
    chain_active_ = false;
    for (auto& f : fresh_) {
      std::sort(f.begin(), f.end());
      f.erase(std::unique(f.begin(), f.end()), f.end());
    }
    return chain_first_;
  }

  // Whether a chain of certified motions joins configuration v of layer i to the first layer.
  bool chainBack(size_t i, int32_t v) {
    if (i == 0) return true;
    if (dead_.count(key(i, v))) return false;
    bool joined = false;
    walkSources(i, v, [&](double, int32_t u) {
      if (refused(i, u, v)) return true;
      if (chain_budget_ == 0 || control_.deadline.expired() || out_.edges_rejected > max_rejections_) return false;
      --chain_budget_;
      if (!motionClear(i, u, v)) {
        if (steer_) {  // the next round relaxes it again (its cheapest clear source)
          fresh_[i].push_back(v);
          chain_first_ = std::min(chain_first_, i);
        }
        return true;
      }
      joined = chainBack(i - 1, u);
      return !joined && chain_budget_ > 0;
    });
    if (!joined) dead_.insert(key(i, v));
    return joined;
  }

  // A layer's sources for bestSource, built at the first need and kept up to date as costs rise.
  const SourceBlocks& blocks(size_t layer) {
    auto it = blocks_.find(layer);
    if (it == blocks_.end())
      it = blocks_.emplace(layer, SourceBlocks(points_[layer], cost_[layer], control_.metric, control_.feature_dims))
               .first;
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

  static uint64_t pairKey(int32_t u, int32_t v) { return static_cast<uint64_t>(u) << 32 | static_cast<uint32_t>(v); }
  static uint64_t key(size_t layer, int32_t v) { return static_cast<uint64_t>(layer) << 32 | static_cast<uint32_t>(v); }

  bool refused(size_t i, int32_t u, int32_t v) const {
    auto it = verdicts_[i].find(pairKey(u, v));
    return it != verdicts_[i].end() && !it->second;
  }

  // Whether the motion from source u (layer i - 1) to target v (layer i) is certified clear, each pair
  // checked once; a pair that is not is excluded for v from then on, a pair that is joins clear_.
  bool motionClear(size_t i, int32_t u, int32_t v) {
    if (!validity_.hasObstacles()) return true;
    auto [it, fresh] = verdicts_[i].try_emplace(pairKey(u, v), true);
    if (!fresh) return it->second;
    ++out_.edges_checked;
    const auto t0 = motion_us_ ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point();
    const uint32_t from = (*layers_[i - 1])[u], to = (*layers_[i])[v];
    it->second = validity_.isMotionValid(rm_.lengths(from), rm_.lengths(to), ends(i - 1, u), ends(i, v));
    if (motion_us_)
      motion_us_->push_back(std::chrono::duration<float, std::micro>(std::chrono::steady_clock::now() - t0).count());
    if (it->second) {
      clear_[i].emplace_back(u, v);
    } else {
      ++out_.edges_rejected;
      if (!chain_active_) ++refused_in_[i];  // the backward search's refusals do not make a layer hot
      auto& sources = excluded_[key(i, v)];
      sources.insert(std::upper_bound(sources.begin(), sources.end(), u), u);
    }
    return it->second;
  }

  // The part distances of configuration k of a layer, computed once per query (a motion check's ends).
  const PartClearances& ends(size_t layer, int32_t k) {
    std::vector<PartClearances>& e = ends_[layer];
    if (e.empty()) {
      PartClearances unknown;
      unknown.fill(-kInf);  // no distance is -inf: marks "not computed"
      e.assign(layers_[layer]->size(), unknown);
    }
    if (e[k][0] == -kInf) e[k] = validity_.partClearances(rm_.lengths((*layers_[layer])[k]));
    return e[k];
  }

  ClearLayeredPath found(const std::vector<size_t>& path) {
    out_.outcome = ClearLayeredPath::Outcome::Found;
    out_.cost = cost_.back()[path.back()];
    out_.waypoints.resize(path.size());
    for (size_t i = 0; i < path.size(); ++i) out_.waypoints[i] = (*layers_[i])[path[i]];
    if (validity_.hasObstacles() && !answer_clearance_) {
      out_.min_clearance = std::numeric_limits<double>::quiet_NaN();
    } else if (validity_.hasObstacles()) {
      std::vector<ArmLengths> lengths;
      for (uint32_t id : out_.waypoints) lengths.push_back(rm_.lengths(id));
      // A motion clear by less than the verdicts' precision may be certified yet not sharpened: its
      // certificate's bound then stands.
      const MotionClearance figure = validity_.pathClearance(lengths);
      out_.min_clearance = figure.clear ? figure.min_clearance : certifiedBound(path);
    }
    return out_;
  }

  // The cheapest complete path over the motions certified so far (ties: lowest cost, then the lowest
  // index), as indices per layer; empty if the certified motions join no start to the last layer.
  std::vector<size_t> incumbent(double& cost) const {
    std::vector<double> reach(layers_[0]->size(), 0.0);
    std::vector<std::vector<int32_t>> via(layers_.size());
    for (size_t i = 1; i < layers_.size(); ++i) {
      std::vector<double> next(layers_[i]->size(), kInf);
      via[i].assign(layers_[i]->size(), -1);
      std::vector<std::pair<int32_t, int32_t>> edges = clear_[i];
      std::sort(edges.begin(), edges.end());  // in increasing source: ties go to the lowest
      for (const auto& [u, v] : edges) {
        if (!(reach[u] < kInf)) continue;
        const double c = reach[u] + edgeWeight(points_[i - 1].features[u], points_[i].features[v], control_.metric);
        if (c < next[v]) {
          next[v] = c;
          via[i][v] = u;
        }
      }
      reach = std::move(next);
    }
    size_t best = 0;
    for (size_t k = 1; k < reach.size(); ++k)
      if (reach[k] < reach[best]) best = k;
    if (reach.empty() || !(reach[best] < kInf)) return {};
    cost = reach[best];
    std::vector<size_t> path(layers_.size());
    path.back() = best;
    for (size_t i = layers_.size() - 1; i > 0; --i) path[i - 1] = static_cast<size_t>(via[i][path[i]]);
    return path;
  }

  // The deadline passed: the best certified path known, or nothing (Timeout).
  ClearLayeredPath atDeadline() {
    double cost = kInf;
    std::vector<size_t> path = validity_.hasObstacles() ? incumbent(cost) : std::vector<size_t>();
    if (path.empty()) {
      out_.outcome = ClearLayeredPath::Outcome::Timeout;
      return out_;
    }
    out_.outcome = ClearLayeredPath::Outcome::Incumbent;
    out_.cost = cost;
    out_.waypoints.resize(path.size());
    for (size_t i = 0; i < path.size(); ++i) out_.waypoints[i] = (*layers_[i])[path[i]];
    // No time for the sharp figure: the certificates' own lower bound.
    out_.min_clearance = certifiedBound(path);
    return out_;
  }

  // The smallest of the certificates' lower bounds along a certified path (out_.waypoints).
  double certifiedBound(const std::vector<size_t>& path) {
    double clearance = kInf;
    for (size_t i = 1; i < path.size(); ++i) {
      const auto u = static_cast<int32_t>(path[i - 1]), v = static_cast<int32_t>(path[i]);
      const MotionClearance c = validity_.certify(rm_.lengths(out_.waypoints[i - 1]), rm_.lengths(out_.waypoints[i]),
                                                  ends(i - 1, u), ends(i, v), Deadline());
      clearance = std::min(clearance, c.min_clearance);
    }
    return clearance;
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
  uint64_t incumbent_after_checks_, incumbent_after_relaxations_;
  std::vector<float>* motion_us_;
  bool answer_clearance_;
  std::vector<std::unordered_map<uint64_t, bool>> verdicts_;     // per layer: (source, target) -> clear
  std::vector<std::vector<std::pair<int32_t, int32_t>>> clear_;  // per layer: the pairs certified clear
  // (layer, target) -> sorted source indices whose motion to it is not clear.
  std::unordered_map<uint64_t, std::vector<int32_t>> excluded_;
  std::vector<std::vector<int32_t>> fresh_;
  std::vector<uint64_t> refused_in_;  // per layer: motions into it refused so far by the lazy rounds
  // certifyBackwards: running, the first layer given an exclusion, the motions left, the configurations found
  // to lead nowhere within the budget.
  bool chain_active_ = false, steer_ = false;
  size_t chain_first_ = 0;
  uint64_t chain_budget_ = 0;
  std::unordered_set<uint64_t> dead_;
  std::vector<std::vector<PartClearances>> ends_;    // per layer, per configuration; -inf: not yet computed
  std::unordered_map<size_t, SourceBlocks> blocks_;  // per layer whose targets needed a best source
  std::vector<std::vector<double>> cost_;
  std::vector<std::vector<int32_t>> pred_;
  std::vector<std::vector<double>> togo_;  // relaxToGo; empty: no bound
  double incumbent_cost_ = kInf;
  size_t incumbent_pairs_ = 0;  // clear pairs when the incumbent was last sought
  ClearLayeredPath out_;
};

}  // namespace

ClearLayeredPath searchClearLayeredPath(ClearLayeredSearchInput input) {
  return ClearLayeredSearch(std::move(input)).run();
}

}  // namespace roadmap
