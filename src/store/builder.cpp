#include "roadmap/builder.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include "roadmap/cube.h"
#include "roadmap/discretization.h"
#include "roadmap/clock.h"
#include "roadmap/fingerprint.h"
#include "roadmap/maintenance.h"
#include "roadmap/thread_pool.h"
#include "shard_file.h"

namespace roadmap {
namespace {

void fsyncPath(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path + ": open for fsync: " + std::strerror(errno));
  int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw std::runtime_error(path + ": fsync: " + std::strerror(errno));
}

std::string newRoadmapId(uint64_t fp) {
  std::string t = utcNow();  // 2026-12-13T18:40:01.123Z
  std::string compact;
  for (char c : t)
    if (std::isdigit(static_cast<unsigned char>(c))) compact += c;
  return compact.substr(0, 8) + "T" + compact.substr(8, 9) + "-" + fingerprintHex(fp).substr(0, 8);
}

// Every configuration with first ordinal s1, in increasing id order: visit(id, tip).
// p3[s] is sample s's tip offset; the tip is computed exactly as SampleSet::tip computes it.
template <class Visit>
void enumerate(const SampleSet& samples, const std::vector<Eigen::Vector3d>& p3, int s1, Visit&& visit) {
  const int n = samples.size();
  for (int s2 = 0; s2 < n; ++s2) {
    const Frame f12 = composeFrames(samples[s1].transform, samples[s2].transform);
    uint32_t id = static_cast<uint32_t>((static_cast<uint64_t>(s1) * n + s2) * n);
    for (int s3 = 0; s3 < n; ++s3, ++id) visit(id, applyFrame(f12, p3[s3]));
  }
}

// The scatter target: one anonymous mapping backed by huge pages where the kernel
// allows, since placing 325M ids at scattered positions is bound by TLB misses.
struct IdArray {
  uint32_t* data = nullptr;
  size_t bytes = 0;
  explicit IdArray(uint64_t count) : bytes(std::max<size_t>(count * sizeof(uint32_t), 1)) {
    void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::runtime_error("cannot allocate " + std::to_string(bytes) + " bytes for ids");
    ::madvise(p, bytes, MADV_HUGEPAGE);
    data = static_cast<uint32_t*>(p);
  }
  void release() {
    if (data) ::munmap(data, bytes);
    data = nullptr;
  }
  ~IdArray() { release(); }
};

struct ThreadSlice {
  int s1_begin = 0, s1_end = 0;
  std::vector<uint32_t> counts;  // per cell of the enclosing grid, later the scatter cursor
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
};

}  // namespace

BuildResult buildRoadmap(const BuildOptions& opt) {
  auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  validate(opt.disc);
  const SampleSet samples(opt.robot, opt.disc);
  const int n = samples.size();
  const uint64_t fp = fingerprint(opt.robot, opt.disc);
  const double d = opt.disc.cube_size;
  const int threads = std::min(resolveThreads(opt.threads), n);
  auto progress = [&](double f, const char* stage) {
    if (opt.progress) opt.progress(f, stage);
  };

  auto notify = [&](const std::vector<std::string>& notes) {
    for (const std::string& n : notes) opt.notice ? opt.notice(n) : (void)std::fprintf(stderr, "%s\n", n.c_str());
  };
  notify(setAsideUnreadableCatalog(opt.store_dir));
  Catalog catalog(opt.store_dir, true);
  catalog.abandonStaleBuilds();
  notify(adoptOrphanRoadmaps(catalog, opt.store_dir));
  const std::string roadmaps_dir = opt.store_dir + "/" + kRoadmapsDir;
  // Directories of killed or failed builds are never referenced by a complete row: remove them.
  if (DIR* dir = ::opendir(roadmaps_dir.c_str())) {
    std::vector<std::string> doomed;
    while (dirent* e = ::readdir(dir)) {
      std::string name = e->d_name;
      if (name == "." || name == ".." || name.rfind(".unrecovered-", 0) == 0) continue;
      auto rec = catalog.find(name.rfind(".tmp-", 0) == 0 ? name.substr(5) : name);
      if (!rec || (rec->status != "complete" && rec->status != "building")) doomed.push_back(name);
    }
    ::closedir(dir);
    for (const std::string& name : doomed) removeTree(roadmaps_dir + "/" + name);
  }

  RoadmapRecord rec;
  rec.robot = opt.robot;
  rec.disc = opt.disc;
  rec.fingerprint = fingerprintHex(fp);
  rec.format_version = kFormatVersion;
  rec.threads = threads;
  rec.created_at = utcNow();
  rec.id = newRoadmapId(fp);
  for (int k = 2; catalog.find(rec.id); ++k) rec.id = newRoadmapId(fp) + "-" + std::to_string(k);
  rec.directory = std::string(kRoadmapsDir) + "/" + rec.id;
  const std::string tmp_dir = roadmaps_dir + "/.tmp-" + rec.id;
  const std::string final_dir = opt.store_dir + "/" + rec.directory;
  catalog.beginBuild(rec);
  catalog.log(rec.id, "info", "build started: " + std::to_string(samples.configurationCount()) +
                                  " configurations, " + std::to_string(threads) + " threads");

  try {
    if (::mkdir(tmp_dir.c_str(), 0755) != 0) throw std::runtime_error(tmp_dir + ": mkdir: " + std::strerror(errno));

    // The arm cannot reach beyond 3 (L + sigma): a grid enclosing every possible tip.
    const double reach = kSections * (opt.robot.L + opt.robot.sigma) + d;
    CubeGrid outer;
    outer.origin = {cubeCoord(-reach, d), cubeCoord(-reach, d), cubeCoord(-reach, d)};
    outer.nx = outer.ny = outer.nz = cubeCoord(reach, d) - outer.origin.x + 1;
    auto outerCell = [&](const Eigen::Vector3d& tip) { return outer.index(cubeOf(tip, d)); };

    std::vector<Eigen::Vector3d> p3(n);
    for (int s = 0; s < n; ++s) p3[s] = samples[s].transform.p;
    std::vector<ThreadSlice> slices(threads);
    for (int t = 0; t < threads; ++t) {
      slices[t].s1_begin = static_cast<int>(static_cast<int64_t>(n) * t / threads);
      slices[t].s1_end = static_cast<int>(static_cast<int64_t>(n) * (t + 1) / threads);
    }
    std::atomic<int> s1_done{0};
    ThreadPool pool(threads);
    auto runPass = [&](const char* stage, auto&& body) {
      s1_done = 0;
      // The pass runs on its own thread (the pool's caller), so that this one can report progress.
      std::thread pass([&] { pool.run(slices.size(), [&](size_t t) { body(slices[t]); }); });
      while (s1_done.load() < n) {
        progress(static_cast<double>(s1_done.load()) / n, stage);
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      pass.join();
      progress(1.0, stage);
      catalog.log(rec.id, "info", std::string(stage) + " done at " + std::to_string(elapsed()) + " s");
    };

    // Pass 1: count the tips of each cell.
    runPass("counting", [&](ThreadSlice& s) {
      s.counts.assign(outer.cellCount(), 0);
      for (int s1 = s.s1_begin; s1 < s.s1_end; ++s1) {
        enumerate(samples, p3, s1, [&](uint32_t, const Eigen::Vector3d& tip) {
          ++s.counts[outerCell(tip)];
          s.lo = s.lo.cwiseMin(tip);
          s.hi = s.hi.cwiseMax(tip);
        });
        ++s1_done;
      }
    });

    for (const ThreadSlice& s : slices) {
      rec.bbox_min = (&s == &slices[0]) ? s.lo : rec.bbox_min.cwiseMin(s.lo);
      rec.bbox_max = (&s == &slices[0]) ? s.hi : rec.bbox_max.cwiseMax(s.hi);
    }
    const CubeKey lo = cubeOf(rec.bbox_min, d), hi = cubeOf(rec.bbox_max, d);
    rec.grid.origin = lo;
    rec.grid.nx = hi.x - lo.x + 1;
    rec.grid.ny = hi.y - lo.y + 1;
    rec.grid.nz = hi.z - lo.z + 1;

    // Offsets over the tight grid; each slice's cursor starts after the earlier slices'
    // tips of the same cell, so every cell lists its ids in increasing order.
    const uint64_t cells = rec.grid.cellCount();
    std::vector<uint64_t> cell_offsets(cells + 1, 0);
    uint64_t total = 0;
    for (uint64_t c = 0; c < cells; ++c) {
      cell_offsets[c] = total;
      uint64_t oc = outer.index(rec.grid.key(c));
      uint64_t in_cell = 0;
      for (ThreadSlice& s : slices) {
        uint64_t k = s.counts[oc];
        s.counts[oc] = static_cast<uint32_t>(total + in_cell);
        in_cell += k;
      }
      if (in_cell > 0) ++rec.nonempty_cubes;
      total += in_cell;
    }
    cell_offsets[cells] = total;
    if (total != samples.configurationCount()) throw std::logic_error("enumeration count mismatch");

    // Pass 2: scatter ids (32-bit cursors suffice: ids < 2^32 and so are their positions).
    IdArray ids(total);
    runPass("placing", [&](ThreadSlice& s) {
      for (int s1 = s.s1_begin; s1 < s.s1_end; ++s1) {
        enumerate(samples, p3, s1, [&](uint32_t id, const Eigen::Vector3d& tip) {
          ids.data[s.counts[outerCell(tip)]++] = id;
        });
        ++s1_done;
      }
    });
    for (ThreadSlice& s : slices) std::vector<uint32_t>().swap(s.counts);

    // Shards: contiguous cell ranges of at most shard_ids ids.
    std::vector<std::pair<uint64_t, uint64_t>> ranges;
    for (uint64_t c = 0; c < cells;) {
      uint64_t e = c + 1;
      while (e < cells && cell_offsets[e + 1] - cell_offsets[c] <= opt.shard_ids) ++e;
      ranges.emplace_back(c, e);
      c = e;
    }
    uint64_t written = 0;
    std::vector<uint32_t> local;
    for (size_t k = 0; k < ranges.size(); ++k) {
      auto [b, e] = ranges[k];
      local.resize(e - b + 1);
      for (uint64_t c = b; c <= e; ++c) local[c - b] = static_cast<uint32_t>(cell_offsets[c] - cell_offsets[b]);
      ShardContents sc;
      sc.fingerprint = fp;
      sc.shard_index = static_cast<uint32_t>(k);
      sc.shard_count = static_cast<uint32_t>(ranges.size());
      sc.samples_per_section = static_cast<uint32_t>(n);
      sc.grid = rec.grid;
      sc.cube_begin = b;
      sc.cube_end = e;
      sc.offsets = local.data();
      sc.ids = ids.data + cell_offsets[b];
      char name[32];
      std::snprintf(name, sizeof name, "shard-%04zu.bin", k);
      WrittenShard w = writeShardFile(tmp_dir + "/" + name, sc);
      ShardRecord sr;
      sr.index = static_cast<int>(k);
      sr.file_name = name;
      sr.cube_begin = b;
      sr.cube_end = e;
      sr.id_count = cell_offsets[e] - cell_offsets[b];
      sr.bytes = w.bytes;
      sr.checksum = fingerprintHex(w.checksum);
      rec.shards.push_back(sr);
      written += w.bytes;
      progress(static_cast<double>(k + 1) / ranges.size(), "writing");
    }
    ids.release();
    catalog.log(rec.id, "info", "writing done at " + std::to_string(elapsed()) + " s");

    // Publication: synced files and manifest, synced rename, then one catalog transaction.
    rec.samples_per_section = static_cast<uint64_t>(n);
    rec.configurations = total;
    rec.status = "complete";
    rec.completed_at = utcNow();
    rec.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    writeManifest(tmp_dir, rec);
    fsyncPath(tmp_dir);
    if (::rename(tmp_dir.c_str(), final_dir.c_str()) != 0)
      throw std::runtime_error(final_dir + ": rename: " + std::strerror(errno));
    fsyncPath(roadmaps_dir);
    catalog.publish(rec);
    catalog.log(rec.id, "info", "published: " + std::to_string(rec.nonempty_cubes) + " non-empty cubes, " +
                                    std::to_string(rec.shards.size()) + " shards, " + std::to_string(written) +
                                    " bytes");
    return {rec, written};
  } catch (const std::exception& e) {
    removeTree(tmp_dir);
    removeTree(final_dir);  // renamed but not published
    try {
      catalog.markFailed(rec.id, e.what());
    } catch (...) {
    }
    throw;
  }
}

}  // namespace roadmap
