// relax-bench: times the layered relaxation alone, on the layers of real bench cases,
// on one thread (CPU time of the calling thread, robust against a loaded machine).
// Not part of the product: a measuring tool for docs/figures.md.
// --dims D times the relaxation of D = 2n coordinates on layers made from the real ones (three
// sections): below 6 the last sections are dropped; above 6 each extra section s takes section
// s - 3's coordinates and grid indices from a shuffled point of the same layer, so that layer
// sizes and spreads stay those of real cases.
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>

#include <map>
#include "cases.h"
#include "kd_relaxation.h"
#include "summary.h"

using namespace roadmap;

namespace {

double cpuSeconds() { return bench::threadCpuSeconds(); }

using RelaxFn = bool (*)(const LayerPoints&, const std::vector<double>&, const LayerPoints&, const RelaxationControl&,
                         RelaxationOutput&);
bool allPairs(const LayerPoints& s, const std::vector<double>& c, const LayerPoints& t, const RelaxationControl& k,
              RelaxationOutput& o) {
  relaxLayerAllPairs(s, c, t, k, o);
  return true;
}

struct Run {
  double seconds = 0;
  uint64_t evaluations = 0;
  std::vector<double> cost;
  std::vector<std::vector<int32_t>> pred;
};

Run relaxChain(std::vector<LayerPoints> layers, RelaxFn fn, const RelaxationControl& control) {
  Run r;
  std::vector<double> cost(layers[0].features.size(), 0.0);
  double t0 = cpuSeconds();
  for (size_t i = 1; i < layers.size(); ++i) {
    RelaxationOutput out;
    fn(layers[i - 1], cost, layers[i], control, out);
    r.evaluations += out.evaluations;
    layers[i].order = std::move(out.target_order);
    cost = std::move(out.cost);
    r.pred.push_back(std::move(out.pred));
  }
  r.seconds = cpuSeconds() - t0;
  r.cost = std::move(cost);
  return r;
}

// The layer with `dims` coordinates (see the head of this file); `seed` draws the shuffles.
LayerPoints withDims(LayerPoints p, int dims, uint64_t seed) {
  const size_t n = p.features.size();
  for (int s = 3; 2 * s < dims; ++s) {
    std::vector<size_t> from(n);
    for (size_t i = 0; i < n; ++i) from[i] = i;
    bench::SplitMix64 rng(seed * 16 + static_cast<uint64_t>(s));
    for (size_t i = n; i > 1; --i) std::swap(from[i - 1], from[rng.below(i)]);
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 2; ++c) {
        p.features[i].v[2 * s + c] = p.features[from[i]].v[2 * (s - 3) + c];
        p.steps[i][2 * s + c] = p.steps[from[i]][2 * (s - 3) + c];
      }
  }
  for (size_t i = 0; i < n; ++i)
    for (int k = dims; k < kMaxFeatureDims; ++k) p.features[i].v[k] = 0, p.steps[i][k] = 0;
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  // --data DIR [--cases N] [--seed S] [--metric angles|actuator] [--max-step K] [--methods old,tiled,allpairs]
  // [--repeat R] [--dims 2|4|6|8|10]
  std::map<std::string, std::string> arg;
  for (int i = 1; i + 1 < argc; i += 2) arg[std::string(argv[i]).substr(2)] = argv[i + 1];
  struct {
    std::map<std::string, std::string>& a;
    bool has(const std::string& k) const { return a.count(k) > 0; }
    std::string str(const std::string& k, const std::string& d) const { return has(k) ? a.at(k) : d; }
    long integer(const std::string& k, long d, long, long) const { return has(k) ? std::stol(a.at(k)) : d; }
  } cl{arg};
  auto rm = Roadmap::openNewest(cl.str("data", ""), OpenOptions{});
  Planner planner(rm, nullptr);
  const size_t count = static_cast<size_t>(cl.integer("cases", 15, 1, 100000));
  const std::string methods = "," + cl.str("methods", "old,tiled") + ",";
  auto cases =
      bench::drawCases(planner, count, cl.has("obstacles"), static_cast<uint64_t>(cl.integer("seed", 1, 0, 1 << 30)));
  RelaxationControl control;
  control.metric = cl.str("metric", "angles") == "actuator" ? Metric::Actuator : Metric::Angles;
  if (cl.has("max-step")) control.max_step = static_cast<int>(cl.integer("max-step", 2, 0, 64));
  control.feature_dims = static_cast<int>(cl.integer("dims", kFeatureDims, 2, kMaxFeatureDims));
  try {
    withFeatureDims(control.feature_dims, [](auto) {});
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "relax-bench: --dims: %s\n", e.what());
    return 2;
  }
  const int repeat = static_cast<int>(cl.integer("repeat", 1, 1, 100));  // the fastest of this many runs
  std::printf("case layers configs pairs");
  const char* names[] = {"old", "tiled", "allpairs"};
  RelaxFn fns[] = {relaxLayer, relaxLayerTiled, allPairs};
  for (const char* n : names)
    if (methods.find("," + std::string(n) + ",") != std::string::npos) std::printf(" %s_ms %s_evals", n, n);
  std::printf(" equal\n");
  double total_ms[3] = {0, 0, 0};
  for (size_t ci = 0; ci < cases.size(); ++ci) {
    PlanQuery q;
    q.start_id = cases[ci].start_id;
    q.goal_point = cases[ci].goal;
    q.options.metric = control.metric;
    PlanResult res = planner.plan(q);
    if (res.status != PlanStatus::Ok) continue;
    std::vector<LayerPoints> layers;
    uint64_t configs = 0, pairs = 0;
    for (size_t i = 0; i < res.cube_path.size(); ++i) {
      std::vector<uint32_t> ids;
      if (i == 0)
        ids = {*q.start_id};
      else {
        IdSpan span = rm->configsIn(res.cube_path[i]);
        ids = std::vector<uint32_t>(span.begin(), span.end());
      }
      LayerPoints p;
      for (uint32_t id : ids) {
        p.features.push_back(planner.feature(id, control.metric));
        p.steps.push_back(planner.steps(id));
      }
      configs += ids.size();
      if (i > 0) pairs += layers.back().features.size() * ids.size();
      layers.push_back(control.feature_dims == kFeatureDims
                           ? std::move(p)
                           : withDims(std::move(p), control.feature_dims, ci * 4096 + i));
    }
    std::printf("%zu %zu %llu %llu", ci, layers.size(), (unsigned long long)configs, (unsigned long long)pairs);
    std::vector<Run> runs;
    for (int m = 0; m < 3; ++m) {
      if (methods.find("," + std::string(names[m]) + ",") == std::string::npos) continue;
      runs.push_back(relaxChain(layers, fns[m], control));
      for (int rep = 1; rep < repeat; ++rep)
        runs.back().seconds = std::min(runs.back().seconds, relaxChain(layers, fns[m], control).seconds);
      std::printf(" %.2f %llu", runs.back().seconds * 1e3, (unsigned long long)runs.back().evaluations);
    }
    bool equal = true;
    for (const Run& r : runs) {
      equal = equal && r.pred == runs[0].pred && r.cost.size() == runs[0].cost.size() &&
              std::memcmp(r.cost.data(), runs[0].cost.data(), r.cost.size() * sizeof(double)) == 0;
    }
    std::printf(" %s\n", equal ? "yes" : "NO");
    for (size_t m = 0; m < runs.size(); ++m) total_ms[m] += runs[m].seconds * 1e3;
    std::fflush(stdout);
  }
  std::printf("total_ms %.1f %.1f %.1f\n", total_ms[0], total_ms[1], total_ms[2]);
  return 0;
}
