// GET /v1/roadmap: the record of the roadmap being served. No request, no errors.
#include "answer.h"
#include "endpoints/endpoints.h"
#include "roadmap/model/robot_json.h"

namespace roadmap::endpoints {

using nlohmann::json;

namespace {

// One count when every section has as many samples (the discretization fields' rule), else one a section.
json sectionSamples(const SampleSet& samples) {
  json counts = json::array();
  bool alike = true;
  for (int i = 0; i < samples.sectionCount(); ++i) {
    counts.push_back(samples.section(i).size());
    alike = alike && samples.section(i).size() == samples.section(0).size();
  }
  return alike ? counts[0] : counts;
}

json render(const Roadmap& rm) {
  const RoadmapRecord& r = rm.record();
  json shards = json::array();
  for (const ShardRecord& s : r.shards)
    shards.push_back({{"file", s.file_name},
                      {"cubes", {s.cube_begin, s.cube_end}},
                      {"ids", s.id_count},
                      {"bytes", s.bytes},
                      {"checksum", s.checksum}});
  return {{"id", r.id},
          {"fingerprint", r.fingerprint},
          {"format_version", r.format_version},
          {"robot", robotToJson(r.robot)},
          {"discretization", discretizationToJson(r.disc)},
          {"samples_per_section", sectionSamples(rm.samples())},
          {"configurations", r.configurations},
          {"cube_size", r.disc.cube_size},
          {"bounding_box", {{"min", vec(r.bbox_min)}, {"max", vec(r.bbox_max)}}},
          {"grid", {{"origin", cubeJson(r.grid.origin)}, {"dims", {r.grid.nx, r.grid.ny, r.grid.nz}}}},
          {"nonempty_cubes", r.nonempty_cubes},
          {"shards", shards},
          {"created_at", r.created_at},
          {"completed_at", r.completed_at},
          {"build_seconds", r.build_seconds}};
}

}  // namespace

json roadmapInfo(const Context& c, const json&) { return render(c.roadmap); }

}  // namespace roadmap::endpoints
