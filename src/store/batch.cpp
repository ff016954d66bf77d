#include "roadmap/store/batch.h"

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "roadmap/model/discretization.h"
#include "roadmap/model/robot_json.h"
#include "roadmap/store/builder.h"
#include "roadmap/store/catalog.h"
#include "roadmap/store/fingerprint.h"
#include "roadmap/store/maintenance.h"
#include "roadmap/util/thread_pool.h"

namespace roadmap {
namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

bool isDirectory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string stemOf(const std::string& path) {
  std::string base = path.substr(path.find_last_of('/') + 1);
  const size_t dot = base.rfind('.');
  return dot == std::string::npos ? base : base.substr(0, dot);
}

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r"), e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

std::string mib(uint64_t bytes) { return std::to_string((bytes + (1 << 19)) >> 20) + " MiB"; }

std::string humanBytes(uint64_t bytes) {
  const char* units[] = {"MiB", "GiB", "TiB", "PiB", "EiB"};
  double v = static_cast<double>(bytes) / (1 << 20);
  int u = 0;
  while (v >= 1024 && u < 4) v /= 1024, ++u;
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.1f %s", v, units[u]);
  return buf;
}

const char* fileKind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  return "not a regular file";
}

void say(const BatchOptions& opt, const std::string& line) {
  if (opt.report) opt.report(line);
}

// The description of one source, or its error in item.error.
std::optional<NamedRobot> readDescription(const BatchOptions& opt, BatchItem& item) {
  nlohmann::json j;
  try {
    j = readDescriptionFile(item.source);
  } catch (const std::invalid_argument& e) {
    item.error = e.what();
    return std::nullopt;
  }
  NamedRobot fallback = opt.fallback;
  if (j.is_object() && !j.contains("name")) {  // a nameless description is named after its file
    fallback.name = stemOf(item.source);
    if (!isValidRobotName(fallback.name)) {
      item.error = item.source + ": no \"name\", and the file name is not a valid robot name";
      return std::nullopt;
    }
  }
  try {
    NamedRobot robot = namedRobotFromJson(j, fallback);
    item.name = robot.name;
    const std::string conflict = flagConflict(robot, opt.fallback, opt.given);
    if (!conflict.empty()) throw std::invalid_argument(conflict);
    if (SampleSet(robot.robot, robot.disc).configurationCount() > (1ull << 32))
      throw std::invalid_argument("discretization: more configurations than 32-bit ids can number");
    return robot;
  } catch (const std::invalid_argument& e) {
    item.error = item.source + ": " + e.what();
    return std::nullopt;
  }
}

// The robot's complete roadmap of this fingerprint, if the catalog lists one whose files are all there with
// the sizes it records (no file is read: checksums are the server's load-time check).
std::optional<RoadmapRecord> trustedRoadmap(Catalog& catalog, const BatchOptions& opt, const BatchItem& item) {
  auto rows = catalog.list(item.name);
  for (auto it = rows.rbegin(); it != rows.rend(); ++it) {
    if (it->status != "complete" || it->fingerprint != item.fingerprint) continue;
    bool whole = !it->shards.empty();
    for (const ShardRecord& s : it->shards) {
      struct stat st {};
      const std::string file = opt.store_dir + "/" + it->directory + "/" + s.file_name;
      if (::stat(file.c_str(), &st) != 0 || static_cast<uint64_t>(st.st_size) != s.bytes) {
        say(opt, "[" + item.name + "] roadmap " + it->id + " is listed complete but " + file +
                     " is missing or of another size; rebuilding");
        whole = false;
        break;
      }
    }
    if (whole) return *it;
  }
  return std::nullopt;
}

struct Child {
  size_t index = 0;
  int fd = -1;
  uint64_t estimate = 0;
  std::string output;
  Clock::time_point started;
};

// In the child: build, apply retention, write the outcome as JSON to fd, exit. Never returns.
[[noreturn]] void buildInChild(const BatchOptions& opt, const NamedRobot& robot, int threads, int fd) {
  nlohmann::json out;
  int code = 0;
  try {
    BuildOptions b;
    b.store_dir = opt.store_dir;
    b.robot_name = robot.name;
    b.robot = robot.robot;
    b.disc = robot.disc;
    b.threads = threads;
    if (opt.shard_ids) b.shard_ids = opt.shard_ids;
    int last_decile = -1;
    std::string last_stage;
    b.progress = [&](double f, const char* stage) {
      const int decile = static_cast<int>(f * 10);
      if (stage == last_stage && decile == last_decile) return;
      last_stage = stage;
      last_decile = decile;
      say(opt, "[" + robot.name + "] " + stage + " " + std::to_string(decile * 10) + "%");
    };
    b.notice = [&](const std::string& note) { say(opt, "[" + robot.name + "] " + note); };
    BuildResult r = buildRoadmap(b);
    Catalog catalog(opt.store_dir, true);
    for (const std::string& note : applyRetention(catalog, opt.store_dir, robot.name, opt.keep)) b.notice(note);
    out = {{"roadmap_id", r.record.id}, {"configurations", r.record.configurations}};
  } catch (const std::exception& e) {
    out = {{"error", e.what()}};
    code = 1;
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  out["peak_rss_bytes"] = static_cast<uint64_t>(ru.ru_maxrss) * 1024;
  const std::string text = out.dump();
  size_t done = 0;
  while (done < text.size()) {
    ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n <= 0 && errno != EINTR) break;
    if (n > 0) done += static_cast<size_t>(n);
  }
  ::_exit(code);
}

std::string describeStatus(int status) {
  if (WIFSIGNALED(status))
    return std::string("build killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
           strsignal(WTERMSIG(status)) + ")";
  if (WIFEXITED(status)) return "build exited with status " + std::to_string(WEXITSTATUS(status));
  return "build ended abnormally";
}

void finish(const BatchOptions& opt, BatchItem& item, Child& child, int status) {
  item.seconds = secondsSince(child.started);
  nlohmann::json out = nlohmann::json::parse(child.output, nullptr, false);
  if (out.is_object()) item.peak_rss_bytes = out.value("peak_rss_bytes", uint64_t{0});
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && out.is_object() && out.contains("roadmap_id")) {
    item.status = "built";
    item.roadmap_id = out["roadmap_id"].get<std::string>();
    item.configurations = out.value("configurations", uint64_t{0});
    return;
  }
  item.status = "failed";
  item.error = out.is_object() && out.contains("error") ? out["error"].get<std::string>() : describeStatus(status);
  if (!WIFEXITED(status)) {  // its row is still 'building': say at once that it is dead
    try {
      Catalog(opt.store_dir, true).abandonStaleBuilds();
    } catch (const std::exception&) {}
  }
}

}  // namespace

std::string flagConflict(const NamedRobot& parsed, const NamedRobot& flags, const GivenFlags& given) {
  auto text = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  if (given.name && parsed.name != flags.name)
    return "--name " + flags.name + ": the description names its robot " + parsed.name;
  const SectionSampling& flag = flags.disc.sections[0];
  const bool alike = sampledAlike(parsed.disc);
  for (int i = 0; i < parsed.disc.sections.size(); ++i) {
    const SectionSampling& s = parsed.disc.sections[i];
    const std::string section = alike ? "" : " (section " + std::to_string(i + 1) + ")";
    if (given.samples && s.samples_per_actuator != flag.samples_per_actuator)
      return "--samples " + std::to_string(flag.samples_per_actuator) +
             ": the description's discretization.samples_per_actuator" + section + " is " +
             std::to_string(s.samples_per_actuator);
    if (given.range && (s.length_min != flag.length_min || s.length_max != flag.length_max))
      return "--range " + text(flag.length_min) + "," + text(flag.length_max) +
             ": the description's discretization range" + section + " is " + text(s.length_min) + "," +
             text(s.length_max);
  }
  if (given.cube && parsed.disc.cube_size != flags.disc.cube_size)
    return "--cube " + text(flags.disc.cube_size) + ": the description's discretization.cube_size is " +
           text(parsed.disc.cube_size);
  return "";
}

std::string readRegularFile(const std::string& path, uint64_t max_bytes) {
  // O_NONBLOCK: opening a FIFO without a writer returns at once; fstat then refuses it.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw std::invalid_argument(path + ": cannot open: " + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw std::invalid_argument(path + ": cannot stat: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw std::invalid_argument(path + ": " + fileKind(st.st_mode) + ", not a file");
  const auto too_large = [&] {
    return std::invalid_argument(path + ": larger than " + std::to_string(max_bytes) + " bytes");
  };
  if (static_cast<uint64_t>(st.st_size) > max_bytes) throw too_large();
  std::string text;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::invalid_argument(path + ": cannot read: " + std::strerror(errno));
    if (n == 0) return text;
    text.append(buf, static_cast<size_t>(n));
    if (text.size() > max_bytes) throw too_large();  // it grew since fstat
  }
}

nlohmann::json readDescriptionFile(const std::string& path) {
  nlohmann::json j = nlohmann::json::parse(readRegularFile(path, kMaxDescriptionBytes), nullptr, false);
  if (j.is_discarded()) throw std::invalid_argument(path + ": not valid JSON");
  return j;
}

std::string overMemoryBudget(const RobotDescription& robot, const Discretization& disc, int threads, uint64_t budget) {
  const uint64_t estimate = estimateBuildPeakBytes(robot, disc, threads);
  if (estimate <= budget) return "";
  std::string fits = "no samples per actuator fit: a larger cube_size";
  Discretization d = disc;
  // The estimate grows with the samples; too few leave no sample inside the ellipse (no roadmap at all).
  int most = 2;
  for (const SectionSampling& s : disc.sections) most = std::max(most, s.samples_per_actuator);
  int lo = 2, hi = most - 1, best = 0;
  while (lo <= hi) {
    const int n = lo + (hi - lo) / 2;
    for (int i = 0; i < d.sections.size(); ++i)
      d.sections[i].samples_per_actuator = std::min(disc.sections[i].samples_per_actuator, n);
    bool fits = true;
    try {
      fits = estimateBuildPeakBytes(robot, d, threads) <= budget;
      if (fits) best = n;
    } catch (const std::invalid_argument&) {}
    if (fits)
      lo = n + 1;
    else
      hi = n - 1;
  }
  const bool alike = sampledAlike(disc);
  if (best)
    fits =
        "at most " + std::to_string(best) + " samples per actuator" + (alike ? "" : " in every section") + " would fit";
  return "its estimated peak memory " + humanBytes(estimate) + " exceeds the memory budget " + humanBytes(budget) +
         ": not built; " + fits + ", or a --memory-budget of at least " + humanBytes(estimate);
}

std::vector<std::string> batchSources(const std::string& path) {
  std::vector<std::string> out;
  if (isDirectory(path)) {
    DIR* d = ::opendir(path.c_str());
    if (!d) throw std::runtime_error(path + ": cannot read the folder: " + std::strerror(errno));
    while (dirent* e = ::readdir(d)) {
      std::string name = e->d_name;
      if (name[0] != '.' && name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0)
        out.push_back(path + "/" + name);
    }
    ::closedir(d);
    std::sort(out.begin(), out.end());
    return out;
  }
  std::istringstream in;
  try {
    in.str(readRegularFile(path, 64ull << 20));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string(e.what()) + " (the batch list)");
  }
  const size_t slash = path.find_last_of('/');
  const std::string base = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  for (std::string line; std::getline(in, line);) {
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    out.push_back(line[0] == '/' ? line : base + line);
  }
  return out;
}

uint64_t defaultMemoryBudget() {
  uint64_t available = 0;
  std::ifstream meminfo("/proc/meminfo");
  for (std::string key; meminfo >> key;) {
    uint64_t kib = 0;
    meminfo >> kib;
    meminfo.ignore(1 << 10, '\n');
    if (key == "MemAvailable:") available = kib * 1024;
  }
  if (available == 0) available = static_cast<uint64_t>(sysconf(_SC_PHYS_PAGES)) * sysconf(_SC_PAGE_SIZE) / 2;
  std::ifstream cgroup("/sys/fs/cgroup/memory.max");
  uint64_t limit = 0;
  if (cgroup >> limit && limit > 0) available = std::min(available, limit);
  return available / 10 * 8;
}

nlohmann::json BatchResult::toJson(const std::string& store_dir) const {
  nlohmann::json robots = nlohmann::json::array();
  for (const BatchItem& i : items) {
    nlohmann::json r = {{"source", i.source}, {"name", i.name}, {"status", i.status}, {"seconds", i.seconds}};
    if (!i.fingerprint.empty()) r["fingerprint"] = i.fingerprint;
    if (!i.roadmap_id.empty()) r["roadmap_id"] = i.roadmap_id;
    if (!i.error.empty()) r["error"] = i.error;
    if (i.status == "built") {
      r["configurations"] = i.configurations;
      r["estimated_peak_bytes"] = i.estimated_peak_bytes;
      r["peak_rss_bytes"] = i.peak_rss_bytes;
    }
    robots.push_back(r);
  }
  return {{"store", store_dir}, {"robots", robots},
          {"built", built},     {"skipped", skipped},
          {"failed", failed},   {"wall_seconds", wall_seconds},
          {"jobs", jobs},       {"memory_budget_bytes", memory_budget}};
}

BatchResult runBatch(const BatchOptions& opt) {
  const Clock::time_point t0 = Clock::now();
  BatchResult result;
  result.jobs = std::max(1, opt.jobs);
  result.memory_budget = opt.memory_budget ? opt.memory_budget : defaultMemoryBudget();
  const int threads_per_build = std::max(1, resolveThreads(opt.threads) / result.jobs);

  StoreBuildLock lock(opt.store_dir, [&](const std::string& note) { say(opt, note); });
  for (const std::string& note : setAsideUnreadableCatalog(opt.store_dir)) say(opt, note);
  std::vector<NamedRobot> robots(opt.sources.size());
  std::vector<size_t> to_build;
  {
    Catalog catalog(opt.store_dir, true);  // created or migrated; recovered below if it was set aside
    for (const std::string& note : adoptOrphanRoadmaps(catalog, opt.store_dir)) say(opt, note);
    std::map<std::string, std::string> source_of;
    for (size_t k = 0; k < opt.sources.size(); ++k) {
      const Clock::time_point t = Clock::now();
      BatchItem item;
      item.source = opt.sources[k];
      item.status = "failed";
      if (std::optional<NamedRobot> robot = readDescription(opt, item)) {
        item.name = robot->name;
        item.fingerprint = fingerprintHex(fingerprint(robot->robot, robot->disc));
        auto [it, fresh] = source_of.emplace(robot->name, item.source);
        if (!fresh) {
          item.error = item.source + ": robot " + robot->name + " is also described by " + it->second;
        } else if (auto existing = trustedRoadmap(catalog, opt, item)) {
          item.status = "skipped";
          item.roadmap_id = existing->id;
          item.configurations = existing->configurations;
        } else if (std::string over =
                       overMemoryBudget(robot->robot, robot->disc, threads_per_build, result.memory_budget);
                   !over.empty()) {
          item.estimated_peak_bytes = estimateBuildPeakBytes(robot->robot, robot->disc, threads_per_build);
          item.error = item.source + ": " + over;
        } else {
          item.status = "pending";
          robots[k] = *robot;
          to_build.push_back(k);
        }
        if (catalog.setDefaultRobotIfUnset(robot->name)) say(opt, "robot " + robot->name + " is the store's default");
      }
      item.seconds = secondsSince(t);
      if (item.status == "skipped")
        say(opt, "[" + item.name + "] skipped: roadmap " + item.roadmap_id + " has this description's fingerprint " +
                     item.fingerprint);
      if (item.status == "failed")
        say(opt, "[" + (item.name.empty() ? item.source : item.name) + "] failed: " + item.error);
      result.items.push_back(item);
    }
  }  // no catalog connection crosses a fork

  std::map<pid_t, Child> running;
  uint64_t in_use = 0;
  size_t next = 0, finished = 0;
  auto progress = [&] {
    int built = 0, failed = 0;
    for (const BatchItem& i : result.items) built += i.status == "built", failed += i.status == "failed";
    say(opt, "batch: " + std::to_string(finished) + "/" + std::to_string(to_build.size()) + " builds done (" +
                 std::to_string(built) + " built, " + std::to_string(failed) + " failed), " +
                 std::to_string(running.size()) + " running");
  };
  while (next < to_build.size() || !running.empty()) {
    while (next < to_build.size() && static_cast<int>(running.size()) < result.jobs) {
      const size_t k = to_build[next];
      BatchItem& item = result.items[k];
      item.estimated_peak_bytes = estimateBuildPeakBytes(robots[k].robot, robots[k].disc, threads_per_build);
      if (!running.empty() && in_use + item.estimated_peak_bytes > result.memory_budget) break;  // wait for memory
      int fds[2];
      if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
      const pid_t parent = ::getpid();
      const pid_t pid = ::fork();
      if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
      if (pid == 0) {
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // a killed batch kills its builds
        if (::getppid() != parent) ::_exit(3);
        ::close(fds[0]);
        for (auto& [other, c] : running) ::close(c.fd);
        buildInChild(opt, robots[k], threads_per_build, fds[1]);
      }
      ::close(fds[1]);
      Child child;
      child.index = k;
      child.fd = fds[0];
      child.estimate = item.estimated_peak_bytes;
      child.started = Clock::now();
      running[pid] = child;
      in_use += child.estimate;
      ++next;
      say(opt, "[" + item.name + "] building (pid " + std::to_string(pid) + ", " + std::to_string(threads_per_build) +
                   " threads, estimated peak " + mib(item.estimated_peak_bytes) + ")");
      progress();
    }
    // Wait for output or for the end of a child's pipe (it exited).
    std::vector<pollfd> fds;
    std::vector<pid_t> pids;
    for (auto& [pid, c] : running) {
      fds.push_back({c.fd, POLLIN, 0});
      pids.push_back(pid);
    }
    if (::poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("poll: ") + std::strerror(errno));
    }
    for (size_t i = 0; i < fds.size(); ++i) {
      if (!fds[i].revents) continue;
      Child& c = running[pids[i]];
      char buf[4096];
      ssize_t n = ::read(c.fd, buf, sizeof buf);
      if (n > 0) {
        c.output.append(buf, static_cast<size_t>(n));
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      ::close(c.fd);
      int status = 0;
      while (::waitpid(pids[i], &status, 0) < 0 && errno == EINTR) {}
      BatchItem& item = result.items[c.index];
      finish(opt, item, c, status);
      in_use -= c.estimate;
      running.erase(pids[i]);
      ++finished;
      if (item.status == "built")
        say(opt, "[" + item.name + "] built roadmap " + item.roadmap_id + " in " + std::to_string(item.seconds) +
                     " s, peak RSS " + mib(item.peak_rss_bytes));
      else
        say(opt, "[" + item.name + "] failed: " + item.error);
      progress();
    }
  }
  for (const BatchItem& i : result.items) {
    result.built += i.status == "built";
    result.skipped += i.status == "skipped";
    result.failed += i.status == "failed";
  }
  result.wall_seconds = secondsSince(t0);
  return result;
}

}  // namespace roadmap
