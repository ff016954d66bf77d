#include "refine_figures.h"

#include "refine_solvers.h"
#include "roadmap/motion/motion_check.h"
#include "roadmap/pipeline/refined_plan.h"

#include <time.h>

#include <algorithm>

namespace roadmap::bench {

using nlohmann::json;

json refineCase(const Planner& planner, const PlanQuery& query, const PlanResult& answer, const IkResult* ik,
                const RefineBenchOptions& options) {
  json rec = {{"none_cost", answer.cost}};
  if (ik && ik->status == PlanStatus::Ok) rec["ik_cost"] = ik->cost;
  for (const std::string& solver : options.solvers)
    for (RefineMode mode : {RefineMode::Cubes, RefineMode::Free}) {
      timespec c0{}, c1{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
      RefinedPath r = refineAnswer(planner, query, answer, mode, Deadline::afterMs(60000), refineSolverByName(solver));
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
      const double cpu_ms = (c1.tv_sec - c0.tv_sec) * 1e3 + (c1.tv_nsec - c0.tv_nsec) * 1e-6;
      // Independent of the refinement's own bookkeeping: the certified check of the answer's whole motion.
      const bool clear =
          query.obstacles.empty() ||
          checkPath(r.waypoints, planner.roadmap().robot(), query.obstacles, query.options.arm_radius).clear;
      rec["refine"][solver][refineModeName(mode)] = {{"cost", r.cost},         {"ms", r.refine_ms},
                                                     {"cpu_ms", cpu_ms},       {"rejected", r.motions_rejected},
                                                     {"improved", r.improved}, {"waypoints", r.waypoints.size()},
                                                     {"colliding", !clear}};
    }
  return rec;
}

namespace {
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}
}  // namespace

json refineSummary(const json& per_case, const RefineBenchOptions& options) {
  json out;
  for (const std::string& solver : options.solvers)
    for (const char* mode : {"cubes", "free"}) {
      std::vector<double> ratio, ms, cpu_ms, ik_ratio;
      size_t with_ik = 0, at_or_below_ik = 0, rejected = 0, improved = 0, colliding = 0;
      for (const json& c : per_case) {
        if (!c.contains("refine")) continue;
        const json& r = c["refine"][solver][mode];
        const double none = c["none_cost"];
        ratio.push_back(none > 0 ? r["cost"].get<double>() / none : 1.0);
        ms.push_back(r["ms"]);
        cpu_ms.push_back(r["cpu_ms"]);
        colliding += r["colliding"].get<bool>();
        rejected += r["rejected"].get<size_t>();
        improved += r["improved"].get<bool>();
        if (c.contains("ik_cost")) {
          ++with_ik;
          at_or_below_ik += r["cost"].get<double>() <= c["ik_cost"].get<double>();
          ik_ratio.push_back(r["cost"].get<double>() / c["ik_cost"].get<double>());
        }
      }
      out[solver][mode] = {{"cases", ratio.size()},
                           {"median_cost_ratio", quantile(ratio, 0.5)},
                           {"p90_cost_ratio", quantile(ratio, 0.9)},
                           {"cases_with_ik", with_ik},
                           {"at_or_below_ik", with_ik ? double(at_or_below_ik) / with_ik : 0.0},
                           {"median_ratio_to_ik", quantile(ik_ratio, 0.5)},
                           {"motions_rejected", rejected},
                           {"improved", improved},
                           {"colliding_motions", colliding},
                           {"median_ms", quantile(ms, 0.5)},
                           {"p95_ms", quantile(ms, 0.95)},
                           {"median_cpu_ms", quantile(cpu_ms, 0.5)},
                           {"p95_cpu_ms", quantile(cpu_ms, 0.95)}};
    }
  return out;
}

}  // namespace roadmap::bench
