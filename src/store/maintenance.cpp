#include "roadmap/store/maintenance.h"

#include <dirent.h>
#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "format.h"
#include "roadmap/model/robot_json.h"
#include "roadmap/store/reader.h"
#include "roadmap/util/clock.h"

namespace roadmap {

using nlohmann::json;

namespace {

json vec3(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }
Eigen::Vector3d vec3(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

bool exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

std::vector<std::string> subdirectories(const std::string& dir) {
  std::vector<std::string> out;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (dirent* e = ::readdir(d)) {
      std::string name = e->d_name;
      if (name != "." && name != ".." && name[0] != '.') out.push_back(name);
    }
    ::closedir(d);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Why SQLite cannot read the catalog, or "" if it can. Only a database that SQLite opens and finds damaged
// (not a database, or its integrity check fails) is unreadable: a catalog locked by another writer is
// waited for (the same 10 s busy timeout as Catalog), and throws if it stays locked, as does any other
// failure (permissions, I/O): those say nothing of the file's contents and must never move it aside.
std::string unreadableReason(const std::string& path) {
  sqlite3* db = nullptr;
  std::string why;
  int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  if (rc == SQLITE_OK) {
    sqlite3_busy_timeout(db, 10000);
    std::string result;
    auto collect = [](void* out, int, char** values, char**) {
      *static_cast<std::string*>(out) += values[0] ? values[0] : "";
      return 0;
    };
    char* err = nullptr;
    rc = sqlite3_exec(db, "PRAGMA quick_check", collect, &result, &err);
    why = rc == SQLITE_OK ? (result == "ok" ? "" : "integrity check: " + result)
                          : (err ? std::string(err) : std::string(sqlite3_errstr(rc)));
    sqlite3_free(err);
  } else {
    why = db ? sqlite3_errmsg(db) : "out of memory";
  }
  sqlite3_close(db);
  const int primary = rc & 0xff;
  if (rc != SQLITE_OK && primary != SQLITE_CORRUPT && primary != SQLITE_NOTADB)
    throw std::runtime_error(path + ": cannot check the catalog (" + why + ")" +
                             (primary == SQLITE_BUSY || primary == SQLITE_LOCKED
                                  ? "; another process holds it locked; it was left as it is, retry later"
                                  : "; it was left as it is"));
  return why;
}

std::string compactUtc() {
  std::string t = utcNow(), out;
  for (char c : t)
    if (std::isdigit(static_cast<unsigned char>(c)) || c == 'T') out += c;
  return out;
}

}  // namespace

json manifestJson(const RoadmapRecord& r) {
  json shards = json::array();
  for (const ShardRecord& s : r.shards)
    shards.push_back({{"index", s.index},
                      {"file_name", s.file_name},
                      {"cube_begin", s.cube_begin},
                      {"cube_end", s.cube_end},
                      {"id_count", s.id_count},
                      {"bytes", s.bytes},
                      {"checksum", s.checksum}});
  return {{"id", r.id},
          {"directory", r.directory},
          {"created_at", r.created_at},
          {"completed_at", r.completed_at},
          {"robot_name", r.robot_name},
          {"robot", robotToJson(r.robot)},
          {"samples_per_actuator", r.disc.sections[0].samples_per_actuator},
          {"length_min", r.disc.sections[0].length_min},
          {"length_max", r.disc.sections[0].length_max},
          {"cube_size", r.disc.cube_size},
          {"discretization", discretizationToJson(r.disc)},
          {"format_version", r.format_version},
          {"fingerprint", r.fingerprint},
          {"samples_per_section", r.samples_per_section},
          {"configurations", r.configurations},
          {"nonempty_cubes", r.nonempty_cubes},
          {"bbox_min", vec3(r.bbox_min)},
          {"bbox_max", vec3(r.bbox_max)},
          {"grid_origin", {r.grid.origin.x, r.grid.origin.y, r.grid.origin.z}},
          {"grid_dims", {r.grid.nx, r.grid.ny, r.grid.nz}},
          {"build_seconds", r.build_seconds},
          {"threads", r.threads},
          {"shards", shards}};
}

RoadmapRecord manifestRecord(const json& j) {
  try {
    RoadmapRecord r;
    r.id = j.at("id").get<std::string>();
    r.status = "complete";
    r.directory = j.at("directory").get<std::string>();
    r.created_at = j.at("created_at").get<std::string>();
    r.completed_at = j.at("completed_at").get<std::string>();
    r.robot_name = j.value("robot_name", std::string(kDefaultRobotName));  // absent before docs/spec.md 12.3
    checkRobotName(r.robot_name);
    r.robot = robotFromJson(j.at("robot"));
    SectionSampling first;
    first.samples_per_actuator = j.at("samples_per_actuator").get<int>();
    first.length_min = j.at("length_min").get<double>();
    first.length_max = j.at("length_max").get<double>();
    r.disc.sections = PerSection<SectionSampling>(3, first);
    r.disc.cube_size = j.at("cube_size").get<double>();
    if (j.contains("discretization"))  // absent before arms of any number of sections
      r.disc = discretizationFromJson(j.at("discretization"), r.robot.sectionCount(), r.disc);
    r.format_version = j.at("format_version").get<uint32_t>();
    r.fingerprint = j.at("fingerprint").get<std::string>();
    r.samples_per_section = j.at("samples_per_section").get<uint64_t>();
    r.configurations = j.at("configurations").get<uint64_t>();
    r.nonempty_cubes = j.at("nonempty_cubes").get<uint64_t>();
    r.bbox_min = vec3(j.at("bbox_min"));
    r.bbox_max = vec3(j.at("bbox_max"));
    const json& o = j.at("grid_origin");
    r.grid.origin = {o.at(0).get<int32_t>(), o.at(1).get<int32_t>(), o.at(2).get<int32_t>()};
    const json& n = j.at("grid_dims");
    r.grid.nx = n.at(0).get<int32_t>();
    r.grid.ny = n.at(1).get<int32_t>();
    r.grid.nz = n.at(2).get<int32_t>();
    r.build_seconds = j.at("build_seconds").get<double>();
    r.threads = j.at("threads").get<int>();
    for (const json& s : j.at("shards")) {
      ShardRecord sr;
      sr.index = s.at("index").get<int>();
      sr.file_name = s.at("file_name").get<std::string>();
      sr.cube_begin = s.at("cube_begin").get<uint64_t>();
      sr.cube_end = s.at("cube_end").get<uint64_t>();
      sr.id_count = s.at("id_count").get<uint64_t>();
      sr.bytes = s.at("bytes").get<uint64_t>();
      sr.checksum = s.at("checksum").get<std::string>();
      if (sr.file_name.find('/') != std::string::npos) throw std::runtime_error("shard file name with a slash");
      r.shards.push_back(sr);
    }
    return r;
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("manifest: ") + e.what());
  }
}

void writeManifest(const std::string& dir, const RoadmapRecord& r) {
  const std::string path = dir + "/" + kManifestFile;
  const std::string text = manifestJson(r).dump(2) + "\n";
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path + ": " + std::strerror(errno));
  bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok) throw std::runtime_error(path + ": write: " + std::strerror(errno));
}

std::vector<std::string> setAsideUnreadableCatalog(const std::string& store_dir) {
  const std::string path = store_dir + "/" + kCatalogFile;
  if (!exists(path)) return {};
  const std::string why = unreadableReason(path);
  if (why.empty()) return {};
  const std::string aside = path + ".corrupt-" + compactUtc();
  if (::rename(path.c_str(), aside.c_str()) != 0)
    throw std::runtime_error(path + " is unreadable (" + why + ") and cannot be moved aside: " + std::strerror(errno));
  std::vector<std::string> notes = {path + " is unreadable (" + why + "); moved aside to " + aside +
                                    "; rebuilding the catalog from the roadmap directories"};
  if (exists(path + "-journal") && ::rename((path + "-journal").c_str(), (aside + "-journal").c_str()) == 0)
    notes.push_back("its journal moved aside to " + aside + "-journal");
  return notes;
}

std::vector<std::string> adoptOrphanRoadmaps(Catalog& catalog, const std::string& store_dir) {
  std::vector<std::string> notes;
  const std::string roadmaps = store_dir + "/" + kRoadmapsDir;
  for (const std::string& name : subdirectories(roadmaps)) {
    if (catalog.find(name)) continue;
    const std::string dir = roadmaps + "/" + name;
    try {
      std::ifstream in(dir + "/" + kManifestFile);
      if (!in) throw std::runtime_error("no " + std::string(kManifestFile));
      json j = json::parse(in, nullptr, false);
      if (j.is_discarded()) throw std::runtime_error(std::string(kManifestFile) + " is not JSON");
      RoadmapRecord rec = manifestRecord(j);
      if (rec.id != name || rec.directory != std::string(kRoadmapsDir) + "/" + name)
        throw std::runtime_error("the manifest names roadmap " + rec.id);
      OpenOptions verify;
      verify.verify_checksums = true;
      Roadmap::open(store_dir, rec, verify);  // fingerprint, every shard header, every checksum
      catalog.adopt(rec);
      notes.push_back("recovered roadmap " + name + " of robot " + rec.robot_name + " (" +
                      std::to_string(rec.shards.size()) + " shards, headers and checksums verified)");
      // Manifests do not say which robot was the default: robot 'default', if recovered, is again.
      if (rec.robot_name == kDefaultRobotName) catalog.setDefaultRobotIfUnset(kDefaultRobotName);
    } catch (const std::exception& e) {
      const std::string aside = roadmaps + "/.unrecovered-" + name;
      ::rename(dir.c_str(), aside.c_str());
      notes.push_back("not recovered: " + dir + ": " + e.what() + "; kept as " + aside);
    }
  }
  return notes;
}

std::vector<std::string> applyRetention(Catalog& catalog, const std::string& store_dir, const std::string& robot,
                                        int keep) {
  if (keep < 1) throw std::invalid_argument("retention must keep at least the newest roadmap");
  std::vector<RoadmapRecord> complete;
  for (RoadmapRecord& r : catalog.list(robot))
    if (r.status == "complete") complete.push_back(std::move(r));
  // The order of Catalog::newestComplete(): the first is the one servers load.
  std::sort(complete.begin(), complete.end(), [](const RoadmapRecord& a, const RoadmapRecord& b) {
    return a.completed_at != b.completed_at ? a.completed_at > b.completed_at : a.id > b.id;
  });
  if (static_cast<int>(complete.size()) <= keep) return {};
  std::vector<std::string> ids;
  for (size_t i = keep; i < complete.size(); ++i) ids.push_back(complete[i].id);
  catalog.markRemoved(ids);
  std::vector<std::string> notes;
  for (size_t i = keep; i < complete.size(); ++i) {
    removeTree(store_dir + "/" + complete[i].directory);
    notes.push_back("removed roadmap " + complete[i].id + " of robot " + robot + " (keeping its " +
                    std::to_string(keep) + " newest)");
  }
  return notes;
}

StoreBuildLock::StoreBuildLock(const std::string& store_dir, const std::function<void(const std::string&)>& notice)
    : path_(store_dir + "/" + kBuildLockFile) {
  if (::mkdir(store_dir.c_str(), 0755) != 0 && errno != EEXIST)
    throw std::runtime_error(store_dir + ": cannot create store directory: " + std::strerror(errno));
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);  // a read-only store: nothing to build anyway
  if (fd_ < 0) return;
  if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) return;
  if (errno != EWOULDBLOCK) throw std::runtime_error(path_ + ": flock: " + std::strerror(errno));
  if (notice) notice("another roadmap-build is working in " + store_dir + " (" + path_ + " is locked); waiting for it");
  while (::flock(fd_, LOCK_EX) != 0)
    if (errno != EINTR) throw std::runtime_error(path_ + ": flock: " + std::strerror(errno));
}

StoreBuildLock::~StoreBuildLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

void removeTree(const std::string& dir) {
  if (DIR* d = ::opendir(dir.c_str())) {
    while (dirent* e = ::readdir(d)) {
      std::string name = e->d_name;
      if (name != "." && name != "..") ::unlink((dir + "/" + name).c_str());
    }
    ::closedir(d);
  }
  ::rmdir(dir.c_str());
}

}  // namespace roadmap
