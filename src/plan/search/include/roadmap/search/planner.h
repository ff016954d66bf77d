// The roadmap planner (docs/spec.md 4): cube path, layers, exact layered relaxation.
// A Planner is immutable and shared by concurrent queries; each plan() call
// keeps its own state (layers, costs, predecessors), bounded by the layers.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "roadmap/collision/obstacles.h"
#include "roadmap/core/deadline.h"
#include "roadmap/core/outcome.h"
#include "roadmap/core/path.h"
#include "roadmap/core/tip_direction.h"
#include "roadmap/model/cube.h"
#include "roadmap/motion/validity.h"
#include "roadmap/relax/layered_relaxation.h"
#include "roadmap/store/reader.h"
#include "roadmap/util/thread_pool.h"

namespace roadmap {

struct PlanOptions {
  Metric metric = Metric::Angles;
  std::optional<int> max_step;  // keep pairs whose every actuator grid index differs by at most k
  double arm_radius = 0.0;
  double timeout_ms = 10000.0;       // the budget of plan(query); <= 0: none
  bool record_motion_times = false;  // the benchmark's figure: PlanStats::motion_check_us
  // Work after which the layered search answers its incumbent (a certified path, deadline_hit set, not
  // proven optimal) when it holds one: motions checked, weights evaluated. 0: no limit (the exact answer).
  uint64_t incumbent_after_checks = 0;
  uint64_t incumbent_after_relaxations = 0;
  // Whether the answer's min_clearance is computed (the sharp figure, within kClearanceTolerance); false:
  // NaN, for a caller that computes it once for the answer it keeps (the portfolio's stages).
  bool answer_clearance = true;
};

struct PlanQuery {
  std::optional<uint32_t> start_id;                       // a start configuration, or
  Eigen::Vector3d start_point = Eigen::Vector3d::Zero();  // a start point (every configuration of its cube)
  Eigen::Vector3d goal_point = Eigen::Vector3d::Zero();
  // The goal layer holds only the goal cube's configurations whose tip tangent it accepts (docs/spec.md 12.4).
  std::optional<TipDirection> goal_direction;
  ObstacleList obstacles;
  PlanOptions options;
};

struct PlanStats {
  size_t layers = 0;
  uint64_t configs = 0;         // configurations in the layers of the final cube path
  uint64_t purged = 0;          // configurations found in collision (all cubes examined)
  uint64_t relaxations = 0;     // edge weights evaluated
  uint64_t cube_searches = 0;   // cube path searches (more than one when cubes turned out blocked)
  uint64_t cubes_blocked = 0;   // cubes left out because none of their configurations is free
  uint64_t edges_checked = 0;   // motions between waypoints given to the certified motion check (docs/spec.md 10.1)
  uint64_t edges_rejected = 0;  // of which not clear, excluded before re-relaxing
  uint64_t rounds = 0;          // relaxations of the layers by the lazy search (1 + re-relaxations)
  double min_clearance =
      INFINITY;  // smallest obstacle distance minus arm_radius along the answer; +inf without obstacles
  double time_ms = 0;
  // With PlanOptions::record_motion_times: each motion check's wall time in microseconds, its ends' part
  // distances included when first computed (they are shared by the motions that follow).
  std::vector<float> motion_check_us;
};

struct PlanResult {
  PlanStatus status = PlanStatus::NoPath;  // Ok, NoPath or Timeout
  PlanReason reason = PlanReason::None;    // for NoPath
  std::string detail;                      // human-readable explanation for no_path / timeout
  double cost = 0;
  std::vector<CubeKey> cube_path;
  Path path;                      // one roadmap configuration per cube of cube_path
  double lower_bound = INFINITY;  // planDirect: see there
  // Ok only: the deadline passed before the optimum was proven; path is the cheapest certified path found by
  // then (docs/spec.md 12.1), not proven optimal, min_clearance a coarser lower bound.
  bool deadline_hit = false;
  PlanStats stats;
};

class Planner {
 public:
  // pool: shared workers for the relaxation (nullptr: the calling thread only). relax: the layer
  // relaxation (relaxLayerTiled; the benchmark's --reference runs relaxLayerAllPairs).
  Planner(std::shared_ptr<const Roadmap> roadmap, ThreadPool* pool, LayerRelaxationFn relax = relaxLayerTiled);

  // Within `deadline`; the one-argument form allows query.options.timeout_ms from now. Past the deadline:
  // Ok with deadline_hit when the layered search holds a certified complete path, else Timeout.
  PlanResult plan(const PlanQuery& query, Deadline deadline) const;
  PlanResult plan(const PlanQuery& query) const { return plan(query, Deadline::afterMs(query.options.timeout_ms)); }
  // The same with the query's validity checker (validityOf(query, deadline)) built by the caller, who shares
  // it with the steps after the search; its deadline is the search's.
  PlanResult plan(const PlanQuery& query, const ValidityChecker& validity) const;

  // The cheapest single certified motion from the start (a configuration, or any free one of the start
  // point's cube) to a free configuration of the goal's cube: the two-layer case of plan(), whose
  // waypoints are [start, goal configuration] and cube_path [start cube, goal cube]. Ok, NoPath for the
  // reasons of the ends (as plan()), Timeout, or Failed when no such motion is clear (detail says why)
  // or more than max_rejections were refused. lower_bound: the cheapest pair before any motion was
  // refused, a lower bound of every path from the start to a roadmap configuration of the goal's cube
  // (the metric's triangle inequality). When start and goal share a cube this is plan().
  PlanResult planDirect(const PlanQuery& query, Deadline deadline, uint64_t max_rejections) const;
  PlanResult planDirect(const PlanQuery& query, const ValidityChecker& validity, uint64_t max_rejections) const;

  // The query's validity checker: the robot, the actuator range, the query's obstacles (held by reference:
  // the query must outlive it) and arm radius, bounded by `deadline`.
  ValidityChecker validityOf(const PlanQuery& query, Deadline deadline) const;

  const Roadmap& roadmap() const { return *roadmap_; }
  // The metric's point for a configuration id.
  Feature feature(uint32_t id, Metric metric) const;
  GridSteps steps(uint32_t id) const;
  bool collides(uint32_t id, const ObstacleList& obstacles, double arm_radius) const;

 private:
  std::shared_ptr<const Roadmap> roadmap_;
  ThreadPool* pool_;
  LayerRelaxationFn relax_;
  PerSection<std::vector<double>> section_features_[kMetricCount];  // per metric and section, 2 per sample
};

}  // namespace roadmap
