// roadmap-build: enumerate every configuration into a new roadmap version of a store.
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

#include "batch_report.h"
#include "roadmap/model/robot_json.h"
#include "roadmap/store/batch.h"
#include "roadmap/store/builder.h"
#include "roadmap/store/fingerprint.h"
#include "roadmap/store/maintenance.h"
#include "roadmap/util/command_line.h"
#include "roadmap/util/progress_bar.h"

namespace roadmap {
namespace {

const char* kUsage =
    "usage: roadmap-build --out DIR [--robot FILE] [--name NAME] [--samples N] [--range MIN,MAX] [--cube D]\n"
    "                     [--threads N] [--shard-ids N] [--keep N] [--if-missing] [--memory-budget BYTES] [--json]\n"
    "       roadmap-build --out DIR --batch PATH [--jobs N] [--memory-budget BYTES] [--summary FILE]\n"
    "                     [--samples N] [--range MIN,MAX] [--cube D] [--threads N] [--keep N] [--json]\n"
    "       roadmap-build --out DIR --set-default NAME\n"
    "       roadmap-build --out DIR --list [--json]\n"
    "  --out DIR        roadmap store (catalog.sqlite + roadmaps/); created if missing\n"
    "  --robot FILE     robot description JSON (schema/robot.schema.json; default: docs/spec.md 1),\n"
    "                   a regular file of at most 1 MiB; every number within its physical range\n"
    "  --name NAME      the robot's name when FILE has none (default: default)\n"
    "  --batch PATH     build every robot described in PATH (a folder of *.json, or a file listing\n"
    "                   one description path a line) that has no complete roadmap of the same\n"
    "                   fingerprint; a description without a name is named after its file\n"
    "  --jobs N         robots built at once (default 1), each build a process of its own\n"
    "  --memory-budget BYTES  the estimated peaks of builds running at once stay within it\n"
    "                   (suffix K, M or G; default 80% of the available memory); a robot whose\n"
    "                   estimate alone exceeds it is refused, not built (a single build checks\n"
    "                   it only when given)\n"
    "  --summary FILE   also write the batch summary as JSON to FILE\n"
    "  --set-default NAME  make NAME the robot the unprefixed routes serve, and exit\n"
    "  --samples N      samples per actuator (default 32)      } where a description leaves\n"
    "  --range MIN,MAX  actuator length range in metres         } its discretization out\n"
    "                   (default -0.0392,0.0392)\n"
    "  --cube D         cube edge in metres (default 0.01)\n"
    "  --threads N      worker threads (default: every core)\n"
    "  --shard-ids N    at most N ids per shard file (default 67108864)\n"
    "  --if-missing     do nothing but print the summary if the store already holds a complete\n"
    "                   roadmap of this robot with the same fingerprint\n"
    "  --keep N         after a robot's build keep its N newest complete roadmaps, remove the others\n"
    "                   (default 2; the newest, the one servers load, is always kept)\n"
    "  --list           list the store's roadmaps (every status) and exit\n"
    "  --json           print the summary (or the list) as JSON on stdout\n"
    "An unreadable catalog.sqlite is moved aside and rebuilt from the roadmap directories that verify.\n"
    "A batch exits 1 if any robot failed; the others are built all the same.\n";

// The store's roadmaps, newest last, with their size on disk.
int listStore(const std::string& store, bool as_json) {
  using namespace roadmap;
  if (::access((store + "/" + kCatalogFile).c_str(), F_OK) != 0) throw std::runtime_error(store + ": no catalog");
  nlohmann::json rows = nlohmann::json::array();
  for (const RoadmapRecord& r : Catalog(store, false).list()) {
    uint64_t bytes = 0;
    for (const ShardRecord& s : r.shards) bytes += s.bytes;
    rows.push_back({{"id", r.id},
                    {"robot", r.robot_name},
                    {"status", r.status},
                    {"created_at", r.created_at},
                    {"completed_at", r.completed_at},
                    {"fingerprint", r.fingerprint},
                    {"samples_per_actuator", discretizationToJson(r.disc)["samples_per_actuator"]},
                    {"cube_size", r.disc.cube_size},
                    {"configurations", r.configurations},
                    {"shards", r.shards.size()},
                    {"bytes", bytes},
                    {"on_disk", ::access((store + "/" + r.directory).c_str(), F_OK) == 0}});
  }
  if (as_json) {
    std::cout << nlohmann::json{{"store", store}, {"roadmaps", rows}}.dump(2) << "\n";
    return 0;
  }
  std::printf("%-32s %-16s %-9s %-24s %-16s %12s %10s\n", "id", "robot", "status", "completed", "fingerprint",
              "configs", "MB");
  for (const auto& r : rows)
    std::printf("%-32s %-16s %-9s %-24s %-16s %12llu %10.1f\n", r["id"].get<std::string>().c_str(),
                r["robot"].get<std::string>().c_str(), r["status"].get<std::string>().c_str(),
                r["completed_at"].get<std::string>().c_str(), r["fingerprint"].get<std::string>().c_str(),
                r["configurations"].get<unsigned long long>(), r["bytes"].get<double>() / 1e6);
  return 0;
}

// The discretization and name of the flags: what a description leaves out.
NamedRobot flagsOf(const CommandLine& cl) {
  NamedRobot flags;
  if (cl.has("name")) {
    flags.name = cl.str("name", "");
    try {
      checkRobotName(flags.name);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--name: ") + e.what());
    }
  }
  SectionSampling sampling;
  sampling.samples_per_actuator = static_cast<int>(cl.integer("samples", 32, 2, 1024));
  if (cl.has("range")) {
    std::string r = cl.str("range", "");
    auto comma = r.find(',');
    char* end = nullptr;
    if (comma == std::string::npos) throw UsageError("--range must be MIN,MAX");
    std::string lo = r.substr(0, comma), hi = r.substr(comma + 1);
    sampling.length_min = std::strtod(lo.c_str(), &end);
    if (lo.empty() || *end != '\0') throw UsageError("--range: '" + lo + "' is not a number");
    sampling.length_max = std::strtod(hi.c_str(), &end);
    if (hi.empty() || *end != '\0') throw UsageError("--range: '" + hi + "' is not a number");
  }
  Discretization& disc = flags.disc;
  disc.sections = PerSection<SectionSampling>(flags.robot.sectionCount(), sampling);
  disc.cube_size = cl.number("cube", 0.01, 1e-4, 1.0);
  try {
    validate(disc, flags.robot.sectionCount());
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  return flags;
}

GivenFlags givenFlags(const CommandLine& cl) {
  GivenFlags given;
  given.name = cl.has("name");
  given.samples = cl.has("samples");
  given.range = cl.has("range");
  given.cube = cl.has("cube");
  return given;
}

int setDefault(const std::string& store, const std::string& name) {
  try {
    checkRobotName(name);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--set-default: ") + e.what());
  }
  StoreBuildLock lock(store,
                      [](const std::string& note) { std::fprintf(stderr, "roadmap-build: %s\n", note.c_str()); });
  Catalog catalog(store, true);
  if (!catalog.robot(name)) throw UsageError("--set-default: the store has no robot " + name);
  catalog.setDefaultRobot(name);
  std::printf("default robot: %s\n", name.c_str());
  return 0;
}

BuildOptions buildOptionsOf(const CommandLine& cl) {
  BuildOptions opt;
  opt.store_dir = cl.str("out", "");
  NamedRobot robot = flagsOf(cl);
  if (cl.has("robot")) {
    try {
      robot = namedRobotFromJson(readDescriptionFile(cl.str("robot", "")), robot);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--robot: ") + e.what());
    }
    const std::string conflict = flagConflict(robot, flagsOf(cl), givenFlags(cl));
    if (!conflict.empty()) throw UsageError("--robot " + cl.str("robot", "") + ": " + conflict);
  }
  opt.robot_name = robot.name;
  opt.robot = robot.robot;
  opt.disc = robot.disc;
  opt.threads = static_cast<int>(cl.integer("threads", 0, 0, 1024));
  opt.shard_ids =
      static_cast<uint64_t>(cl.integer("shard-ids", static_cast<long long>(kDefaultShardIds), 1, 1ll << 32));
  return opt;
}

// With --if-missing: the store's complete roadmap for this robot and discretization, if any (a corrupt
// catalog is set aside and rebuilt from the verified shards first).
std::optional<RoadmapRecord> existingRoadmap(const BuildOptions& opt) {
  std::optional<RoadmapRecord> existing;
  if (::access((opt.store_dir + "/" + kCatalogFile).c_str(), F_OK) != 0) return existing;
  auto notes = setAsideUnreadableCatalog(opt.store_dir);  // then recover before looking
  for (const std::string& note : notes) opt.notice(note);
  if (!notes.empty()) {
    Catalog catalog(opt.store_dir, true);
    for (const std::string& note : adoptOrphanRoadmaps(catalog, opt.store_dir)) opt.notice(note);
  }
  for (RoadmapRecord& r : Catalog(opt.store_dir, false).list(opt.robot_name))
    if (r.status == "complete" && r.fingerprint == fingerprintHex(fingerprint(opt.robot, opt.disc))) existing = r;
  return existing;
}

void printSummary(const BuildResult& res, bool as_json) {
  const RoadmapRecord& r = res.record;
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  Eigen::Vector3d size = (r.bbox_max - r.bbox_min) * 100.0;
  if (as_json) {
    nlohmann::json j = {{"id", r.id},
                        {"robot", r.robot_name},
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
    std::printf("roadmap %s of robot %s\n", r.id.c_str(), r.robot_name.c_str());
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
}

}  // namespace
}  // namespace roadmap

int main(int argc, char** argv) {
  using namespace roadmap;
  return runTool("roadmap-build", kUsage, argc, argv, [&]() -> int {
    CommandLine cl(argc, argv,
                   {"out", "robot", "name", "samples", "range", "cube", "threads", "shard-ids", "keep", "batch", "jobs",
                    "memory-budget", "summary", "set-default"},
                   {"json", "if-missing", "list"});
    if (!cl.has("out")) throw UsageError("--out DIR is required");
    if (cl.has("list")) return listStore(cl.str("out", ""), cl.has("json"));
    if (cl.has("set-default")) return setDefault(cl.str("out", ""), cl.str("set-default", ""));
    const int keep = static_cast<int>(cl.integer("keep", 2, 1, 1000000));
    if (cl.has("batch")) {
      for (const char* single : {"robot", "name", "if-missing"})
        if (cl.has(single)) throw UsageError(std::string("--") + single + " does not go with --batch");
      BatchOptions b;
      b.store_dir = cl.str("out", "");
      b.sources = batchSources(cl.str("batch", ""));
      b.fallback = flagsOf(cl);
      b.given = givenFlags(cl);
      b.jobs = static_cast<int>(cl.integer("jobs", 1, 1, 256));
      if (cl.has("memory-budget")) b.memory_budget = parseBytes("--memory-budget", cl.str("memory-budget", ""));
      b.threads = static_cast<int>(cl.integer("threads", 0, 0, 1024));
      b.shard_ids =
          static_cast<uint64_t>(cl.integer("shard-ids", static_cast<long long>(kDefaultShardIds), 1, 1ll << 32));
      b.keep = keep;
      b.report = [](const std::string& line) { std::fprintf(stderr, "roadmap-build: %s\n", line.c_str()); };
      return reportBatch(runBatch(b), b.store_dir, cl.has("json"), cl.str("summary", ""));
    }
    for (const char* batch_only : {"jobs", "summary"})
      if (cl.has(batch_only)) throw UsageError(std::string("--") + batch_only + " goes with --batch only");
    BuildOptions opt = buildOptionsOf(cl);
    if (cl.has("memory-budget")) {
      const std::string over = overMemoryBudget(opt.robot, opt.disc, opt.threads,
                                                parseBytes("--memory-budget", cl.str("memory-budget", "")));
      if (!over.empty()) throw std::runtime_error("robot " + opt.robot_name + ": " + over);
    }
    ProgressBar bar;
    opt.progress = [&](double f, const char* stage) { bar.update(stage, f); };
    opt.notice = [](const std::string& note) { std::fprintf(stderr, "roadmap-build: %s\n", note.c_str()); };

    // Builds in one store take turns: recovery, the build and retention all see one builder at a time.
    StoreBuildLock lock(opt.store_dir, opt.notice);
    BuildResult res;
    std::optional<RoadmapRecord> existing;
    if (cl.has("if-missing")) existing = existingRoadmap(opt);
    if (existing) {
      res.record = *existing;
      for (const ShardRecord& s : existing->shards) res.bytes_on_disk += s.bytes;
      std::fprintf(stderr, "roadmap-build: the store already holds roadmap %s for this robot; not rebuilding\n",
                   existing->id.c_str());
    } else {
      res = buildRoadmap(opt);
      Catalog catalog(opt.store_dir, true);
      for (const std::string& note : applyRetention(catalog, opt.store_dir, opt.robot_name, keep))
        std::fprintf(stderr, "roadmap-build: %s\n", note.c_str());
    }
    printSummary(res, cl.has("json"));
    return 0;
  });
}
