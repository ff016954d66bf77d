#include "roadmap/store/builder.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include "roadmap/model/cube.h"
#include "roadmap/model/discretization.h"
#include "roadmap/store/fingerprint.h"
#include "roadmap/store/maintenance.h"
#include "roadmap/util/clock.h"
#include "roadmap/util/thread_pool.h"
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

// The configurations whose first `section` ordinals are fixed (their id prefix and the frame of the
// sections before), in increasing id order: visit(id, tip). pt[s] is the last section's sample s tip
// offset; tips are computed exactly as SampleSet::tip computes them.
template <class Visit>
void enumerateFrom(const SampleSet& samples, const std::vector<Eigen::Vector3d>& pt, int section, const Frame& prefix,
                   uint32_t id_prefix, Visit& visit) {
  const SectionSamples& here = samples.section(section);
  const int n = here.size();
  if (section == samples.sectionCount() - 1) {
    uint32_t id = id_prefix * static_cast<uint32_t>(n);
    for (int s = 0; s < n; ++s, ++id) visit(id, applyFrame(prefix, pt[s]));
    return;
  }
  for (int s = 0; s < n; ++s)
    enumerateFrom(samples, pt, section + 1, composeFrames(prefix, here[s].transform),
                  id_prefix * static_cast<uint32_t>(n) + static_cast<uint32_t>(s), visit);
}

// Every configuration with first ordinal s1, in increasing id order.
template <class Visit>
void enumerate(const SampleSet& samples, const std::vector<Eigen::Vector3d>& pt, int s1, Visit&& visit) {
  const Frame& first = samples.section(0)[s1].transform;
  if (samples.sectionCount() == 1)
    visit(static_cast<uint32_t>(s1), first.p);
  else
    enumerateFrom(samples, pt, 1, first, static_cast<uint32_t>(s1), visit);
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

// The arm cannot reach beyond the sum of its sections' L + sigma: a grid enclosing every possible tip.
CubeGrid enclosingGrid(const RobotDescription& robot, double d) {
  double reach = d;
  for (const SectionGeometry& s : robot.sections) reach += s.L + s.sigma;
  CubeGrid outer;
  outer.origin = {cubeCoord(-reach, d), cubeCoord(-reach, d), cubeCoord(-reach, d)};
  outer.nx = outer.ny = outer.nz = cubeCoord(reach, d) - outer.origin.x + 1;
  return outer;
}

void notify(const BuildOptions& opt, const std::vector<std::string>& notes) {
  for (const std::string& n : notes) opt.notice ? opt.notice(n) : (void)std::fprintf(stderr, "%s\n", n.c_str());
}

// One build: its inputs, its catalog row and its directories.
class Build {
 public:
  Build(const BuildOptions& opt)
      : opt_(opt),
        samples_(opt.robot, opt.disc),
        n_(samples_.section(0).size()),
        fp_(fingerprint(opt.robot, opt.disc)),
        d_(opt.disc.cube_size),
        threads_(std::min(resolveThreads(opt.threads), n_)),
        catalog_(opt.store_dir, true),
        roadmaps_dir_(opt.store_dir + "/" + kRoadmapsDir),
        pool_(threads_) {}

  BuildResult run() {
    catalog_.abandonStaleBuilds();
    notify(opt_, adoptOrphanRoadmaps(catalog_, opt_.store_dir));  // after a lost catalog: what verifies
    removeDeadBuilds();
    beginRecord();
    try {
      if (::mkdir(tmp_dir_.c_str(), 0755) != 0) throw std::runtime_error(tmp_dir_ + ": mkdir: " + std::strerror(errno));
      uint64_t written = enumerateAndWrite();
      publish(written);
      return {rec_, written};
    } catch (const std::exception& e) {
      removeTree(tmp_dir_);
      removeTree(final_dir_);  // renamed but not published
      try {
        catalog_.markFailed(rec_.id, e.what());
      } catch (...) {}
      throw;
    }
  }

 private:
  const BuildOptions& opt_;
  const SampleSet samples_;
  const int n_;
  const uint64_t fp_;
  const double d_;
  const int threads_;
  Catalog catalog_;
  const std::string roadmaps_dir_;
  ThreadPool pool_;
  RoadmapRecord rec_;
  std::string tmp_dir_, final_dir_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  std::atomic<int> s1_done_{0};

  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  void progress(double f, const char* stage) const {
    if (opt_.progress) opt_.progress(f, stage);
  }

  // Directories of killed or failed builds are never referenced by a complete row: remove them.
  void removeDeadBuilds() {
    DIR* dir = ::opendir(roadmaps_dir_.c_str());
    if (!dir) return;
    std::vector<std::string> doomed;
    while (dirent* e = ::readdir(dir)) {
      std::string name = e->d_name;
      if (name == "." || name == ".." || name.rfind(".unrecovered-", 0) == 0) continue;
      auto rec = catalog_.find(name.rfind(".tmp-", 0) == 0 ? name.substr(5) : name);
      if (!rec || (rec->status != "complete" && rec->status != "building")) doomed.push_back(name);
    }
    ::closedir(dir);
    for (const std::string& name : doomed) removeTree(roadmaps_dir_ + "/" + name);
  }

  void beginRecord() {
    rec_.robot_name = opt_.robot_name;
    rec_.robot = opt_.robot;
    rec_.disc = opt_.disc;
    rec_.fingerprint = fingerprintHex(fp_);
    rec_.format_version = kFormatVersion;
    rec_.threads = threads_;
    rec_.created_at = utcNow();
    rec_.id = newRoadmapId(fp_);
    for (int k = 2; catalog_.find(rec_.id); ++k) rec_.id = newRoadmapId(fp_) + "-" + std::to_string(k);
    rec_.directory = std::string(kRoadmapsDir) + "/" + rec_.id;
    tmp_dir_ = roadmaps_dir_ + "/.tmp-" + rec_.id;
    final_dir_ = opt_.store_dir + "/" + rec_.directory;
    catalog_.beginBuild(rec_);
    catalog_.setDefaultRobotIfUnset(rec_.robot_name);  // a store's first robot is its default
    catalog_.log(rec_.id, "info",
                 "build of robot " + rec_.robot_name + " started: " + std::to_string(samples_.configurationCount()) +
                     " configurations, " + std::to_string(threads_) + " threads");
  }

  // Runs body(slice) for every slice on the pool while this thread reports progress.
  template <class Body>
  void runPass(const char* stage, std::vector<ThreadSlice>& slices, Body&& body) {
    s1_done_ = 0;
    // The pass runs on its own thread (the pool's caller), so that this one can report progress.
    std::thread pass([&] { pool_.run(slices.size(), [&](size_t t) { body(slices[t]); }); });
    while (s1_done_.load() < n_) {
      progress(static_cast<double>(s1_done_.load()) / n_, stage);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    pass.join();
    progress(1.0, stage);
    catalog_.log(rec_.id, "info", std::string(stage) + " done at " + std::to_string(elapsed()) + " s");
  }

  // Pass 1: count the tips of each cell of the enclosing grid; the bounding box and tight grid.
  void countTips(const CubeGrid& outer, const std::vector<Eigen::Vector3d>& p3, std::vector<ThreadSlice>& slices) {
    runPass("counting", slices, [&](ThreadSlice& s) {
      s.counts.assign(outer.cellCount(), 0);
      for (int s1 = s.s1_begin; s1 < s.s1_end; ++s1) {
        enumerate(samples_, p3, s1, [&](uint32_t, const Eigen::Vector3d& tip) {
          ++s.counts[outer.index(cubeOf(tip, d_))];
          s.lo = s.lo.cwiseMin(tip);
          s.hi = s.hi.cwiseMax(tip);
        });
        ++s1_done_;
      }
    });
    for (const ThreadSlice& s : slices) {
      rec_.bbox_min = (&s == &slices[0]) ? s.lo : rec_.bbox_min.cwiseMin(s.lo);
      rec_.bbox_max = (&s == &slices[0]) ? s.hi : rec_.bbox_max.cwiseMax(s.hi);
    }
    const CubeKey lo = cubeOf(rec_.bbox_min, d_), hi = cubeOf(rec_.bbox_max, d_);
    rec_.grid.origin = lo;
    rec_.grid.nx = hi.x - lo.x + 1;
    rec_.grid.ny = hi.y - lo.y + 1;
    rec_.grid.nz = hi.z - lo.z + 1;
  }

  // Offsets over the tight grid; each slice's cursor starts after the earlier slices'
  // tips of the same cell, so every cell lists its ids in increasing order.
  std::vector<uint64_t> cellOffsets(const CubeGrid& outer, std::vector<ThreadSlice>& slices) {
    const uint64_t cells = rec_.grid.cellCount();
    std::vector<uint64_t> cell_offsets(cells + 1, 0);
    uint64_t total = 0;
    for (uint64_t c = 0; c < cells; ++c) {
      cell_offsets[c] = total;
      uint64_t oc = outer.index(rec_.grid.key(c));
      uint64_t in_cell = 0;
      for (ThreadSlice& s : slices) {
        uint64_t k = s.counts[oc];
        s.counts[oc] = static_cast<uint32_t>(total + in_cell);
        in_cell += k;
      }
      if (in_cell > 0) ++rec_.nonempty_cubes;
      total += in_cell;
    }
    cell_offsets[cells] = total;
    if (total != samples_.configurationCount()) throw std::logic_error("enumeration count mismatch");
    return cell_offsets;
  }

  // Pass 2: scatter ids (32-bit cursors suffice: ids < 2^32 and so are their positions).
  void placeIds(const CubeGrid& outer, const std::vector<Eigen::Vector3d>& p3, std::vector<ThreadSlice>& slices,
                IdArray& ids) {
    runPass("placing", slices, [&](ThreadSlice& s) {
      for (int s1 = s.s1_begin; s1 < s.s1_end; ++s1) {
        enumerate(samples_, p3, s1, [&](uint32_t id, const Eigen::Vector3d& tip) {
          ids.data[s.counts[outer.index(cubeOf(tip, d_))]++] = id;
        });
        ++s1_done_;
      }
    });
    for (ThreadSlice& s : slices) std::vector<uint32_t>().swap(s.counts);
  }

  uint64_t enumerateAndWrite() {
    const CubeGrid outer = enclosingGrid(opt_.robot, d_);
    const SectionSamples& last = samples_.section(samples_.sectionCount() - 1);
    std::vector<Eigen::Vector3d> p3(last.size());
    for (int s = 0; s < last.size(); ++s) p3[s] = last[s].transform.p;
    std::vector<ThreadSlice> slices(threads_);
    for (int t = 0; t < threads_; ++t) {
      slices[t].s1_begin = static_cast<int>(static_cast<int64_t>(n_) * t / threads_);
      slices[t].s1_end = static_cast<int>(static_cast<int64_t>(n_) * (t + 1) / threads_);
    }
    countTips(outer, p3, slices);
    const std::vector<uint64_t> cell_offsets = cellOffsets(outer, slices);
    IdArray ids(cell_offsets.back());
    placeIds(outer, p3, slices, ids);
    uint64_t written = writeShards(cell_offsets, ids);
    ids.release();
    catalog_.log(rec_.id, "info", "writing done at " + std::to_string(elapsed()) + " s");
    rec_.configurations = cell_offsets.back();
    return written;
  }

  // Shards: contiguous cell ranges of at most shard_ids ids.
  uint64_t writeShards(const std::vector<uint64_t>& cell_offsets, const IdArray& ids) {
    const uint64_t cells = cell_offsets.size() - 1;
    std::vector<std::pair<uint64_t, uint64_t>> ranges;
    for (uint64_t c = 0; c < cells;) {
      uint64_t e = c + 1;
      while (e < cells && cell_offsets[e + 1] - cell_offsets[c] <= opt_.shard_ids) ++e;
      ranges.emplace_back(c, e);
      c = e;
    }
    uint64_t written = 0;
    for (size_t k = 0; k < ranges.size(); ++k) {
      written += writeShard(k, ranges.size(), ranges[k].first, ranges[k].second, cell_offsets, ids);
      progress(static_cast<double>(k + 1) / ranges.size(), "writing");
    }
    return written;
  }

  uint64_t writeShard(size_t k, size_t count, uint64_t b, uint64_t e, const std::vector<uint64_t>& cell_offsets,
                      const IdArray& ids) {
    std::vector<uint32_t> local(e - b + 1);
    for (uint64_t c = b; c <= e; ++c) local[c - b] = static_cast<uint32_t>(cell_offsets[c] - cell_offsets[b]);
    ShardContents sc;
    sc.fingerprint = fp_;
    sc.shard_index = static_cast<uint32_t>(k);
    sc.shard_count = static_cast<uint32_t>(count);
    sc.section_samples = sectionSampleCounts(samples_);
    sc.grid = rec_.grid;
    sc.cube_begin = b;
    sc.cube_end = e;
    sc.offsets = local.data();
    sc.ids = ids.data + cell_offsets[b];
    char name[32];
    std::snprintf(name, sizeof name, "shard-%04zu.bin", k);
    WrittenShard w = writeShardFile(tmp_dir_ + "/" + name, sc);
    ShardRecord sr;
    sr.index = static_cast<int>(k);
    sr.file_name = name;
    sr.cube_begin = b;
    sr.cube_end = e;
    sr.id_count = cell_offsets[e] - cell_offsets[b];
    sr.bytes = w.bytes;
    sr.checksum = fingerprintHex(w.checksum);
    rec_.shards.push_back(sr);
    return w.bytes;
  }

  // Publication: synced files, synced rename, then one catalog transaction.
  // Synced files and manifest, synced rename, then one catalog transaction.
  void publish(uint64_t written) {
    rec_.samples_per_section = static_cast<uint64_t>(n_);  // section 1's; the others follow from the description
    rec_.status = "complete";
    rec_.completed_at = utcNow();
    rec_.build_seconds = elapsed();
    writeManifest(tmp_dir_, rec_);
    fsyncPath(tmp_dir_);
    if (::rename(tmp_dir_.c_str(), final_dir_.c_str()) != 0)
      throw std::runtime_error(final_dir_ + ": rename: " + std::strerror(errno));
    fsyncPath(roadmaps_dir_);
    catalog_.publish(rec_);
    catalog_.log(rec_.id, "info",
                 "published: " + std::to_string(rec_.nonempty_cubes) + " non-empty cubes, " +
                     std::to_string(rec_.shards.size()) + " shards, " + std::to_string(written) + " bytes");
  }
};

}  // namespace

uint64_t estimateBuildPeakBytes(const RobotDescription& robot, const Discretization& disc, int threads) {
  const SampleSet samples(robot, disc);
  const uint64_t cells = enclosingGrid(robot, disc.cube_size).cellCount();
  const uint64_t workers =
      static_cast<uint64_t>(std::max(1, std::min(resolveThreads(threads), samples.section(0).size())));
  constexpr uint64_t kBase = 32ull << 20;  // the program, its libraries, the catalog
  // In floating point: a grid of huge sections must saturate, never wrap round to a small estimate.
  const long double bytes = 4.0L * samples.configurationCount() + (4.0L * workers + 12.0L) * cells + kBase;
  return bytes >= 18446744073709549568.0L ? UINT64_MAX : static_cast<uint64_t>(bytes);
}

BuildResult buildRoadmap(const BuildOptions& opt) {
  validate(opt.disc, opt.robot.sectionCount());
  checkRobotName(opt.robot_name);
  notify(opt, setAsideUnreadableCatalog(opt.store_dir));  // before Build opens the catalog
  return Build(opt).run();
}

}  // namespace roadmap
