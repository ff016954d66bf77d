// roadmap-clearance-bench: the cost of one clearance query per configuration for point clouds, with
// and without the distance field (docs/obstacles.md): preparation (k-d tree and field), inCollision
// (the planner's test) and the three arc distances (the motion check's), on one thread, in CPU time.
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>

#include "camera_scene.h"
#include "cases.h"
#include "roadmap/api/request.h"
#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/util/command_line.h"
#include "shapes.h"
#include "summary.h"

using namespace roadmap;
using namespace roadmap::bench;

namespace {

const char* kUsage =
    "usage: roadmap-clearance-bench --data DIR [--configs N] [--seed S] [--field-voxel LIST]\n"
    "  --configs N         random configurations per measurement (default 200000; arc distances: N / 10)\n"
    "  --field-voxel LIST  comma-separated: none (k-d tree only), auto, or a voxel in metres (default none,auto)\n"
    "Scenes: the camera scene (150,000 points), one 20,000-point cloud and 2,000 points per sphere (case 0 of\n"
    "the obstacle set of --seed).\n";

// This thread's CPU time, milliseconds: steadier than wall time on a shared machine.
double cpuMs() { return 1e3 * bench::threadCpuSeconds(); }

struct Scene {
  std::string name;
  std::vector<std::pair<std::vector<Eigen::Vector3d>, double>> clouds;  // points, radius
};

void measure(const Roadmap& rm, const Scene& scene, const std::string& voxel, size_t configs, uint64_t seed) {
  DistanceFieldOptions field;
  if (voxel != "none") {
    EngineLimits limits;
    limits.field_voxel_size = voxel == "auto" ? 0.0 : std::stod(voxel);
    field = fieldOptionsFor(rm, limits, 0.0);
  }
  double t0 = cpuMs();
  ObstacleList list;
  for (const auto& [pts, r] : scene.clouds) list.push_back(std::make_shared<PointCloud>(pts, r, field));
  const double prepare_ms = (cpuMs() - t0);
  double voxel_used = 0;
  for (const auto& ob : list)
    if (auto* c = dynamic_cast<const PointCloud*>(ob.get()); c && c->field()) voxel_used = c->field()->voxelSize();
  SplitMix64 rng(seed);
  std::vector<uint32_t> ids(configs);
  for (uint32_t& id : ids) id = static_cast<uint32_t>(rng.below(rm.configurationCount()));
  const RobotDescription& robot = rm.robot();
  size_t hits = 0;
  t0 = cpuMs();
  for (uint32_t id : ids) hits += inCollision(rm.samples().pose(rm.ordinals(id)), robot, list, 0.0);
  const double collide_us = 1000 * (cpuMs() - t0) / configs;
  double sum = 0;
  const size_t arcs = std::max<size_t>(1, configs / 10);
  t0 = cpuMs();
  for (size_t k = 0; k < arcs; ++k) {
    const ArmPose pose = rm.samples().pose(rm.ordinals(ids[k]));
    for (const auto& ob : list)
      for (int j = 0; j < robot.sectionCount(); ++j)
        sum += ob->distanceToArc(pose.section_base[j], pose.arcs[j], robot.sections[j].L);
  }
  const double arc_us = 1000 * (cpuMs() - t0) / arcs;
  std::printf("%-12s field %-5s voxel %.4f m  points %7zu  prepare %7.1f ms  bytes %9zu  inCollision %6.3f us/config "
              "(%.1f%% collide)  3 arc distances %7.3f us/config  (checksum %.6g)\n",
              scene.name.c_str(), voxel.c_str(), voxel_used, scene.clouds.empty() ? 0 : [&] {
                size_t n = 0;
                for (const auto& c : scene.clouds) n += c.first.size();
                return n;
              }(), prepare_ms, obstacleBytes(list), collide_us, 100.0 * hits / configs, arc_us, sum);
}

// Upload: the request body's text parsed, the cloud read and prepared (k-d tree and field), as the
// server does for a query; CPU time of this thread.
void measureUpload(const Roadmap& rm, const CameraScene& scene, size_t points) {
  nlohmann::json arr = nlohmann::json::array();
  for (size_t k = 0; k < points; ++k) {
    const Eigen::Vector3d& p = scene.points[k * scene.points.size() / points];
    arr.push_back({std::round(p.x() * 1e6) / 1e6, std::round(p.y() * 1e6) / 1e6, std::round(p.z() * 1e6) / 1e6});
  }
  const std::string body =
      nlohmann::json::array({{{"type", "points"}, {"points", arr}, {"radius", scene.point_radius}}}).dump();
  EngineLimits limits;
  limits.max_points = points;
  double t0 = cpuMs();
  const nlohmann::json parsed = nlohmann::json::parse(body);
  const double parse_ms = cpuMs() - t0;
  t0 = cpuMs();
  const ObstacleList tree_only = parseObstacles(&parsed, 1, points, DistanceFieldOptions{});
  const double tree_ms = cpuMs() - t0;
  t0 = cpuMs();
  const ObstacleList list = parseObstacles(&parsed, 1, points, fieldOptionsFor(rm, limits, 0.0));
  const double field_ms = cpuMs() - t0;
  std::printf(
      "upload %7zu points  %6.1f MB of JSON  parse %6.1f ms  read + k-d tree %6.1f ms  read + k-d tree + field "
      "%6.1f ms  (bytes %zu)\n",
      points, body.size() / 1e6, parse_ms, tree_ms, field_ms, obstacleBytes(list));
}

}  // namespace

int main(int argc, char** argv) {
  return runTool("roadmap-clearance-bench", kUsage, argc, argv, [&]() -> int {
    CommandLine cl(argc, argv, {"data", "configs", "seed", "field-voxel"}, {});
    if (!cl.has("data")) throw UsageError("--data DIR is required");
    const size_t configs = static_cast<size_t>(cl.integer("configs", 200000, 1, 100000000));
    const uint64_t seed = static_cast<uint64_t>(cl.integer("seed", 1, 0, 1ll << 62));
    auto rm = Roadmap::openNewest(cl.str("data", ""), OpenOptions{false, 0});
    ThreadPool pool(1);
    Planner planner(rm, &pool);
    const BenchCase c = drawCases(planner, 1, true, seed)[0];
    std::vector<Scene> scenes;
    const CameraScene all_hits = cameraScene(seed, 0);
    for (size_t n : {size_t{100000}, all_hits.points.size()}) measureUpload(*rm, all_hits, n);
    const CameraScene camera = cameraScene(seed, 150000);
    scenes.push_back({"camera", {{camera.points, camera.point_radius}}});
    for (const auto& [name, n] : {std::pair<const char*, size_t>{"cloud20k", 20000}, {"points2000", 0}}) {
      Scene s{name, {}};
      for (const auto& ob : caseObstacles(c, ObstacleKind::Points, n, seed, 0).list) {
        auto* cloud = dynamic_cast<const PointCloud*>(ob.get());
        s.clouds.push_back({cloud->points(), cloud->radius()});
      }
      scenes.push_back(s);
    }
    const std::string list = cl.str("field-voxel", "none,auto") + ",";
    for (const Scene& s : scenes)
      for (size_t at = 0, comma; (comma = list.find(',', at)) != std::string::npos; at = comma + 1)
        if (comma > at) measure(*rm, s, list.substr(at, comma - at), configs, seed);
    return 0;
  });
}
