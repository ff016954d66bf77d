// roadmap-build: enumerate every configuration into a new roadmap version of a store.
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

#include "roadmap/builder.h"
#include "roadmap/command_line.h"
#include "roadmap/fingerprint.h"
#include "roadmap/progress_bar.h"
#include "roadmap/robot_json.h"

namespace {

const char* kUsage =
    "usage: roadmap-build --out DIR [--robot FILE] [--samples N] [--range MIN,MAX] [--cube D]\n"
    "                     [--threads N] [--shard-ids N] [--if-missing] [--json]\n"
    "  --out DIR        roadmap store (catalog.sqlite + roadmaps/); created if missing\n"
    "  --robot FILE     robot description JSON (default: SPEC section 1)\n"
    "  --samples N      samples per actuator (default 32)\n"
    "  --range MIN,MAX  actuator length range in metres (default -0.0392,0.0392)\n"
    "  --cube D         cube edge in metres (default 0.01)\n"
    "  --threads N      worker threads (default: every core)\n"
    "  --shard-ids N    at most N ids per shard file (default 67108864)\n"
    "  --if-missing     do nothing but print the summary if the store already holds a complete\n"
    "                   roadmap with the same fingerprint\n"
    "  --json           print the summary as JSON on stdout\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace roadmap;
  return runTool("roadmap-build", kUsage, [&]() -> int {
    if (CommandLine::wantsHelp(argc, argv)) {
      std::cout << kUsage;
      return 0;
    }
    CommandLine cl(argc, argv, {"out", "robot", "samples", "range", "cube", "threads", "shard-ids"}, {"json", "if-missing"});
    if (!cl.has("out")) throw UsageError("--out DIR is required");
    BuildOptions opt;
    opt.store_dir = cl.str("out", "");
    if (cl.has("robot")) {
      std::ifstream in(cl.str("robot", ""));
      if (!in) throw UsageError("--robot: cannot read " + cl.str("robot", ""));
      nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
      if (j.is_discarded()) throw UsageError("--robot: " + cl.str("robot", "") + " is not valid JSON");
      try {
        opt.robot = robotFromJson(j);
      } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--robot: ") + e.what());
      }
    }
    opt.disc.samples_per_actuator = static_cast<int>(cl.integer("samples", 32, 2, 1024));
    if (cl.has("range")) {
      std::string r = cl.str("range", "");
      auto comma = r.find(',');
      char* end = nullptr;
      if (comma == std::string::npos) throw UsageError("--range must be MIN,MAX");
      std::string lo = r.substr(0, comma), hi = r.substr(comma + 1);
      opt.disc.length_min = std::strtod(lo.c_str(), &end);
      if (lo.empty() || *end != '\0') throw UsageError("--range: '" + lo + "' is not a number");
      opt.disc.length_max = std::strtod(hi.c_str(), &end);
      if (hi.empty() || *end != '\0') throw UsageError("--range: '" + hi + "' is not a number");
    }
    opt.disc.cube_size = cl.number("cube", 0.01, 1e-4, 1.0);
    opt.threads = static_cast<int>(cl.integer("threads", 0, 0, 1024));
    opt.shard_ids = static_cast<uint64_t>(cl.integer("shard-ids", static_cast<long long>(kDefaultShardIds), 1,
                                                     1ll << 32));
    try {
      validate(opt.disc);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
    ProgressBar bar;
    opt.progress = [&](double f, const char* stage) { bar.update(stage, f); };

    BuildResult res;
    std::optional<RoadmapRecord> existing;
    if (cl.has("if-missing") && ::access((opt.store_dir + "/" + kCatalogFile).c_str(), F_OK) == 0) {
      for (RoadmapRecord& r : Catalog(opt.store_dir, false).list())
        if (r.status == "complete" && r.fingerprint == fingerprintHex(fingerprint(opt.robot, opt.disc))) existing = r;
    }
    if (existing) {
      res.record = *existing;
      for (const ShardRecord& s : existing->shards) res.bytes_on_disk += s.bytes;
      std::fprintf(stderr, "roadmap-build: the store already holds roadmap %s for this robot; not rebuilding\n",
                   existing->id.c_str());
    } else {
      res = buildRoadmap(opt);
    }
    const RoadmapRecord& r = res.record;
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    Eigen::Vector3d size = (r.bbox_max - r.bbox_min) * 100.0;
    if (cl.has("json")) {
      nlohmann::json j = {{"id", r.id},
                          {"fingerprint", r.fingerprint},
                          {"samples_per_section", r.samples_per_section},
                          {"configurations", r.configurations},
                          {"nonempty_cubes", r.nonempty_cubes},
                          {"bbox_min", {r.bbox_min[0], r.bbox_min[1], r.bbox_min[2]}},
                          {"bbox_max", {r.bbox_max[0], r.bbox_max[1], r.bbox_max[2]}},
                          {"shards", r.shards.size()},
                          {"bytes_on_disk", res.bytes_on_disk},
                          {"wall_seconds", r.build_seconds},
                          {"peak_rss_bytes", static_cast<uint64_t>(ru.ru_maxrss) * 1024},
                          {"threads", r.threads}};
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("roadmap %s\n", r.id.c_str());
      std::printf("  fingerprint          %s\n", r.fingerprint.c_str());
      std::printf("  samples per section  %llu\n", static_cast<unsigned long long>(r.samples_per_section));
      std::printf("  configurations       %llu\n", static_cast<unsigned long long>(r.configurations));
      std::printf("  non-empty cubes      %llu\n", static_cast<unsigned long long>(r.nonempty_cubes));
      std::printf("  tip bounding box     x [%.4f, %.4f]  y [%.4f, %.4f]  z [%.4f, %.4f] m\n", r.bbox_min[0],
                  r.bbox_max[0], r.bbox_min[1], r.bbox_max[1], r.bbox_min[2], r.bbox_max[2]);
      std::printf("                       %.1f x %.1f x %.1f cm\n", size[0], size[1], size[2]);
      std::printf("  shards               %zu, %llu bytes\n", r.shards.size(),
                  static_cast<unsigned long long>(res.bytes_on_disk));
      std::printf("  build                %.2f s wall, %d threads, peak RSS %.0f MiB\n", r.build_seconds, r.threads,
                  ru.ru_maxrss / 1024.0);
    }
    return 0;
  });
}
