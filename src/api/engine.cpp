#include "roadmap/engine.h"

#include "answer.h"
#include "roadmap/refined_plan.h"

namespace roadmap {

using nlohmann::json;

Engine::Engine(std::shared_ptr<const Roadmap> roadmap, ThreadPool* pool, EngineLimits limits)
    : roadmap_(std::move(roadmap)), planner_(roadmap_, pool), limits_(limits) {}

json Engine::plan(const json& req) const {
  QueryRequest q = parseQueryRequest(req, *roadmap_, limits_);
  PlanQuery pq;
  if (q.start.is_point) pq.start_point = q.start.point;
  else pq.start_id = q.start.id;
  pq.goal_point = q.goal;
  pq.obstacles = q.obstacles;
  pq.options = q.options.plan;
  const Deadline deadline = Deadline::afterMs(pq.options.timeout_ms);  // one for every stage of the query
  PlanResult r = planner_.plan(pq, deadline);
  if (r.status == PlanStatus::Timeout) throw RequestError(ErrorCode::DeadlineExceeded, r.detail);
  if (r.status != PlanStatus::Ok) return planAnswer(r, q, *roadmap_, nullptr, deadline);
  const RefinedPath refined = refineAnswer(planner_, pq, r, q.options.refine, deadline);
  return planAnswer(r, q, *roadmap_, &refined, deadline);
}

json Engine::ik(const json& req) const {
  QueryRequest q = parseQueryRequest(req, *roadmap_, limits_);
  if (q.start.is_point)
    throw RequestError(ErrorCode::StartConfigurationRequired,
                       "the IK baseline starts from a configuration: give start.id or start.lengths");
  IkOptions opt;
  opt.max_iterations = limits_.ik_max_iterations;
  opt.deadline = Deadline::afterMs(q.options.plan.timeout_ms);
  const ValidityChecker validity(roadmap_->robot(), roadmap_->record().disc, q.obstacles, q.options.plan.arm_radius);
  IkResult r = runIkBaseline(validity, roadmap_->record().disc, roadmap_->lengths(q.start.id), q.goal,
                             q.options.plan.metric, opt);
  if (r.status == PlanStatus::Timeout) throw RequestError(ErrorCode::DeadlineExceeded, "the IK baseline exceeded its deadline");
  return ikAnswer(r, q, *roadmap_, opt.deadline);
}

json Engine::fk(const json& req) const { return fkAnswer(parseFkRequest(req, *roadmap_), *roadmap_); }

json Engine::roadmapInfo(const json&) const { return roadmapAnswer(roadmap_->record()); }

}  // namespace roadmap
