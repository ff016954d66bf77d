// roadmap-prepare-bench: what a scene replaced from one depth frame costs before it can be planned
// against (docs/obstacles.md): every hit of the 640x480 camera scene, then duplicate removal or voxel
// downsampling, the k-d tree and the distance field at the server's default voxel choice, step by
// step; median and p95 over repetitions, wall and process CPU time (all pool threads).
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <iostream>
#include <map>

#include <nlohmann/json.hpp>

#include "camera_scene.h"
#include "roadmap/api/request.h"
#include "roadmap/collision/cloud_downsample.h"
#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/util/command_line.h"
#include "roadmap/util/thread_pool.h"
#include "summary.h"

using namespace roadmap;
using namespace roadmap::bench;

namespace {

const char* kUsage =
    "usage: roadmap-prepare-bench --data DIR [--reps N] [--threads T] [--downsample LIST] [--seed S]\n"
    "  --reps N          repetitions of each measurement (default 30)\n"
    "  --threads T       threads of the pool building the field, the caller included (default 2)\n"
    "  --downsample LIST comma-separated voxel_size values in metres, 0 for none (default 0,0.005)\n"
    "The cloud: every hit of the camera scene of --seed (about 210,000 points).\n";

double processCpuMs() { return 1e3 * bench::processCpuSeconds(); }
double threadCpuMs() { return 1e3 * bench::threadCpuSeconds(); }
long minorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}
double wallMs() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Wall and CPU samples of each named step, printed in the order first met.
struct Samples {
  std::vector<std::string> order;
  std::map<std::string, std::array<std::vector<double>, 4>> by_step;  // wall, CPU, caller CPU, faults
  template <class Fn>
  auto time(const std::string& step, Fn&& fn) {
    const double w = wallMs(), c = processCpuMs(), t = threadCpuMs();
    const long f = minorFaults();
    auto out = fn();
    add(step, {wallMs() - w, processCpuMs() - c, threadCpuMs() - t, double(minorFaults() - f)});
    return out;
  }
  void add(const std::string& step, const std::array<double, 4>& sample) {
    if (!by_step.count(step)) order.push_back(step);
    for (int k = 0; k < 4; ++k) by_step[step][k].push_back(sample[k]);
  }
  std::array<double, 4> last(const std::string& step) const {
    std::array<double, 4> out;
    for (int k = 0; k < 4; ++k) out[k] = by_step.at(step)[k].back();
    return out;
  }
  static double quantile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(q * v.size())) - 1)];
  }
  void print() const {
    std::printf("  %-30s %10s %10s %10s %10s %10s %8s\n", "step", "wall med", "wall p95", "cpu med", "cpu p95",
                "caller cpu", "faults");
    for (const std::string& s : order) {
      const auto& v = by_step.at(s);
      std::printf("  %-30s %7.2f ms %7.2f ms %7.2f ms %7.2f ms %7.2f ms %8.0f\n", s.c_str(), quantile(v[0], 0.5),
                  quantile(v[0], 0.95), quantile(v[1], 0.5), quantile(v[1], 0.95), quantile(v[2], 0.5),
                  quantile(v[3], 0.5));
    }
  }
};

// FNV-1a over the bits of doubles: equal digests across builds show the same cloud and field.
struct Digest {
  uint64_t h = 0xCBF29CE484222325ull;
  void add(double v) {
    uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    for (int k = 0; k < 8; ++k) h = (h ^ ((b >> (8 * k)) & 0xFF)) * 0x100000001B3ull;
  }
};
uint64_t digestOf(const std::vector<Eigen::Vector3d>& pts) {
  Digest d;
  for (const Eigen::Vector3d& p : pts)
    for (int a = 0; a < 3; ++a) d.add(p[a]);
  return d.h;
}
// Both bounds at every voxel centre (a function of the grid's value there) and the grid's frame.
uint64_t digestOf(const DistanceField& f) {
  Digest d;
  const Eigen::Vector3i n = f.dims();
  for (int a = 0; a < 3; ++a) d.add(f.origin()[a]);
  d.add(f.voxelSize());
  for (int z = 0; z < n[2]; ++z)
    for (int y = 0; y < n[1]; ++y)
      for (int x = 0; x < n[0]; ++x) {
        const Eigen::Vector3d c = f.origin() + f.voxelSize() * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5);
        d.add(f.lowerBound(c));
        d.add(f.upperBound(c));
      }
  return d.h;
}

}  // namespace

int main(int argc, char** argv) {
  return runTool("roadmap-prepare-bench", kUsage, argc, argv, [&]() -> int {
    CommandLine cl(argc, argv, {"data", "reps", "threads", "downsample", "seed"}, {});
    if (!cl.has("data")) throw UsageError("--data DIR is required");
    const int reps = static_cast<int>(cl.integer("reps", 30, 1, 100000));
    const int threads = static_cast<int>(cl.integer("threads", 2, 1, 256));
    const uint64_t seed = static_cast<uint64_t>(cl.integer("seed", 1, 0, 1ll << 62));
    auto rm = Roadmap::openNewest(cl.str("data", ""), OpenOptions{false, 0});
    ThreadPool pool(threads);
    const CameraScene scene = cameraScene(seed, 0);
    const double radius = scene.point_radius;
    // A scene upload's options: default limits, arm radius 0, the automatic voxel.
    DistanceFieldOptions field = fieldOptionsFor(*rm, EngineLimits{}, 0.0);
    field.pool = &pool;
    DistanceFieldOptions automatic = field;
    automatic.voxel_size = chooseVoxelSize(radius, 0.0);
    std::printf("camera scene: %zu hits, point radius %.4f m, %d thread(s), %d repetitions\n", scene.points.size(),
                radius, threads, reps);
    const std::string list = cl.str("downsample", "0,0.005") + ",";
    for (size_t at = 0, comma; (comma = list.find(',', at)) != std::string::npos; at = comma + 1) {
      if (comma == at) continue;
      const double voxel = std::stod(list.substr(at, comma - at));
      Samples s;
      size_t kept = 0;
      Eigen::Vector3i dims(0, 0, 0);
      double field_voxel = 0;
      size_t bytes = 0;
      uint64_t points_digest = 0, field_digest = 0;
      for (int r = 0; r < reps; ++r) {
        std::vector<Eigen::Vector3d> input = scene.points;
        const std::string removal = voxel > 0 ? "voxel downsampling" : "duplicate removal";
        std::vector<Eigen::Vector3d> pts = s.time(removal, [&] {
          return voxel > 0 ? downsampleToVoxels(std::move(input), voxel) : withoutDuplicates(std::move(input));
        });
        kept = pts.size();
        if (r == 0) points_digest = digestOf(pts);
        // The parts of the cloud's preparation alone, then the cloud as the server builds it.
        std::vector<Eigen::Vector3d> copy = pts;
        s.time("k-d tree + bounds", [&] { return std::make_unique<PointCloud>(std::move(copy), radius); });
        auto f = s.time("distance field", [&] { return DistanceField::build(pts, automatic, kFieldCloudMargin); });
        if (f) {
          dims = f->dims();
          field_voxel = f->voxelSize();
          if (r == 0) field_digest = digestOf(*f);
        }
        auto cloud = s.time("cloud: tree + bounds + field",
                            [&] { return std::make_unique<PointCloud>(std::move(pts), radius, field); });
        bytes = cloud->bytes();
        std::array<double, 4> total = s.last(removal);
        for (int k = 0; k < 4; ++k) total[k] += s.last("cloud: tree + bounds + field")[k];
        s.add("total: removal + cloud", total);
      }
      std::printf(
          "%s: %zu points kept; field %dx%dx%d voxels of %.4f m; cloud %zu bytes; digests: points %016llx, "
          "field %016llx\n",
          voxel > 0 ? ("voxel_size " + std::to_string(voxel)).c_str() : "no downsampling", kept, dims[0], dims[1],
          dims[2], field_voxel, bytes, (unsigned long long)points_digest, (unsigned long long)field_digest);
      s.print();
    }
    // The server's path from a parsed scene document (the JSON numbers read into the cloud, then as above).
    nlohmann::json arr = nlohmann::json::array();
    for (const Eigen::Vector3d& p : scene.points)
      arr.push_back({std::round(p.x() * 1e6) / 1e6, std::round(p.y() * 1e6) / 1e6, std::round(p.z() * 1e6) / 1e6});
    const nlohmann::json doc = nlohmann::json::array({{{"type", "points"}, {"points", arr}, {"radius", radius}}});
    Samples s;
    // A scene upload also digests its document as dumped text (src/api/endpoints/scenes.cpp).
    const std::string text = s.time("JSON document dumped", [&] { return doc.dump(); });
    s.time("JSON text parsed (nlohmann)", [&] { return nlohmann::json::parse(text).size(); });
    for (int r = 0; r < reps; ++r) {
      ObstacleList list = s.time("parseObstacles: read + removal + cloud", [&] {
        return parseObstacles(&doc, 1, scene.points.size(),
                              fieldOptionsFor(*rm, EngineLimits{}, 0.0, Deadline(), &pool));
      });
    }
    std::printf("scene document: %zu points, %.1f MB of JSON\n", scene.points.size(), text.size() / 1e6);
    s.print();
    return 0;
  });
}
