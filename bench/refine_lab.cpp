// Development harness (not installed, not a test): plans N bench cases once, saves the seeds,
// then refines the saved seeds with the given solvers, so solver changes are measured quickly.
//   refine-lab --data DIR --cases N --save FILE [--obstacles]
//   refine-lab --data DIR --load FILE --solvers newton,al
#include <fstream>
#include <iostream>

#include "cases.h"
#include "refine_figures.h"
#include "roadmap/util/command_line.h"

using namespace roadmap;
using namespace roadmap::bench;
using nlohmann::json;

int main(int argc, char** argv) {
  CommandLine cl(argc, argv, {"data", "cases", "save", "load", "solvers"}, {"obstacles"});
  OpenOptions open;
  open.verify_checksums = false;
  auto rm = Roadmap::openNewest(cl.str("data", ""), open);
  ThreadPool pool(2);
  Planner planner(rm, &pool);
  if (cl.has("save")) {
    json out = json::array();
    for (const BenchCase& c : drawCases(planner, cl.integer("cases", 20, 1, 100000), cl.has("obstacles"), 1)) {
      PlanQuery q;
      q.start_id = c.start_id;
      q.goal_point = c.goal;
      q.obstacles = obstaclesOf(c);
      PlanResult r = planner.plan(q);
      if (r.status != PlanStatus::Ok) continue;
      json cubes = json::array(), spheres = json::array();
      for (const CubeKey& k : r.cube_path) cubes.push_back({k.x, k.y, k.z});
      for (const SphereSpec& s : c.spheres) spheres.push_back({s.center[0], s.center[1], s.center[2], s.radius});
      out.push_back({{"start", c.start_id},
                     {"goal", {c.goal[0], c.goal[1], c.goal[2]}},
                     {"ids", r.path.roadmapIds()},
                     {"cubes", cubes},
                     {"cost", r.cost},
                     {"spheres", spheres}});
      std::cerr << "." << std::flush;
    }
    std::ofstream(cl.str("save", "")) << out.dump();
    return 0;
  }
  json cases = json::parse(std::ifstream(cl.str("load", "")));
  RefineBenchOptions opt;
  opt.solvers.clear();
  std::string list = cl.str("solvers", "newton") + ",";
  for (size_t at = 0, comma; (comma = list.find(',', at)) != std::string::npos; at = comma + 1)
    if (comma > at) opt.solvers.push_back(list.substr(at, comma - at));
  json per_case = json::array();
  for (const json& c : cases) {
    PlanQuery q;
    q.start_id = c["start"].get<uint32_t>();
    q.goal_point = Eigen::Vector3d(c["goal"][0].get<double>(), c["goal"][1].get<double>(), c["goal"][2].get<double>());
    for (const json& s : c["spheres"])
      q.obstacles.push_back(std::make_shared<Sphere>(Eigen::Vector3d(s[0], s[1], s[2]), s[3].get<double>()));
    PlanResult r;
    r.status = PlanStatus::Ok;
    r.cost = c["cost"];
    for (uint32_t id : c["ids"].get<std::vector<uint32_t>>()) r.path.waypoints.push_back({rm->lengths(id), id});
    for (const json& k : c["cubes"]) r.cube_path.push_back({k[0], k[1], k[2]});
    const ValidityChecker validity(rm->robot(), rm->record().disc, q.obstacles, 0.0);
    IkResult ik =
        runIkBaseline(validity, rm->record().disc, rm->lengths(*q.start_id), q.goal_point, Metric::Angles, IkOptions{});
    per_case.push_back(refineCase(planner, q, r, &ik, opt));
  }
  std::cout << refineSummary(per_case, opt).dump(1) << "\n";
}
