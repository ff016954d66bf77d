#include "roadmap/store/catalog.h"

#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <ctime>
#include <fstream>
#include <stdexcept>

#include "catalog_sql.h"
#include "format.h"
#include "roadmap/model/robot_json.h"
#include "roadmap/util/clock.h"

namespace roadmap {
namespace {

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& path) : db_(db), path_(path) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) fail("prepare");
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement& bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.c_str(), -1, SQLITE_TRANSIENT);
    return *this;
  }
  Statement& bind(int i, double v) {
    sqlite3_bind_double(stmt_, i, v);
    return *this;
  }
  Statement& bind(int i, int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  bool step() {
    int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail("step");
    return false;
  }
  std::string text(int c) const {
    const unsigned char* t = sqlite3_column_text(stmt_, c);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  double real(int c) const { return sqlite3_column_double(stmt_, c); }
  int64_t integer(int c) const { return sqlite3_column_int64(stmt_, c); }
  bool isNull(int c) const { return sqlite3_column_type(stmt_, c) == SQLITE_NULL; }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string path_;
  [[noreturn]] void fail(const char* what) {
    throw std::runtime_error(path_ + ": sqlite " + what + ": " + sqlite3_errmsg(db_));
  }
};

// The columns of versions 1 and 2 (version 3 adds robot_name last).
const char* kColumnsV2 =
    "id, status, directory, created_at, completed_at, robot_json, samples_per_actuator, length_min, length_max, "
    "cube_size, format_version, fingerprint, samples_per_section, configurations, nonempty_cubes, bbox_min_x, "
    "bbox_min_y, bbox_min_z, bbox_max_x, bbox_max_y, bbox_max_z, grid_origin_x, grid_origin_y, grid_origin_z, "
    "grid_nx, grid_ny, grid_nz, build_seconds, threads";
const char* kStoredColumnsV2 =
    "id, status, directory, created_at, completed_at, robot_json, samples_per_actuator, length_min, length_max, "
    "cube_size, format_version, fingerprint, samples_per_section, configurations, nonempty_cubes, bbox_min_x, "
    "bbox_min_y, bbox_min_z, bbox_max_x, bbox_max_y, bbox_max_z, grid_origin_x, grid_origin_y, grid_origin_z, "
    "grid_nx, grid_ny, grid_nz, build_seconds, threads, builder_pid, builder_host";

// The robot description a roadmap was built from, canonical (schema/robot.schema.json).
std::string descriptionOf(const RoadmapRecord& r) {
  NamedRobot named;
  named.name = r.robot_name;
  named.robot = r.robot;
  named.disc = r.disc;
  return namedRobotToJson(named).dump();
}

}  // namespace

Catalog::Catalog(const std::string& store_dir, bool create) : path_(store_dir + "/" + kCatalogFile) {
  if (create) {
    if (mkdir(store_dir.c_str(), 0755) != 0 && errno != EEXIST)
      throw std::runtime_error(store_dir + ": cannot create store directory");
    std::string roadmaps = store_dir + "/" + kRoadmapsDir;
    if (mkdir(roadmaps.c_str(), 0755) != 0 && errno != EEXIST)
      throw std::runtime_error(roadmaps + ": cannot create directory");
  }
  int flags = create ? (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) : SQLITE_OPEN_READONLY;
  if (sqlite3_open_v2(path_.c_str(), &db_, flags | SQLITE_OPEN_FULLMUTEX, nullptr) != SQLITE_OK) {
    std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error(path_ + ": cannot open catalog: " + msg);
  }
  // A constructor that throws runs no destructor: the connection (and its file) is closed here.
  try {
    sqlite3_busy_timeout(db_, 10000);
    if (create) {
      // A rollback journal, not WAL: readers then need no write access (read-only volumes).
      exec("PRAGMA journal_mode = DELETE");
      exec("PRAGMA synchronous = FULL");
    }
    int64_t v = 0;
    {
      Statement version(db_, "PRAGMA user_version", path_);
      version.step();
      v = version.integer(0);
    }
    if (v < 0 || v > kCatalogSchemaVersion || (v == 0 && !create))
      throw std::runtime_error(path_ + ": catalog schema version " + std::to_string(v) + ", this program reads 1 to " +
                               std::to_string(kCatalogSchemaVersion) + (v == 0 ? " (not a roadmap catalog)" : ""));
    schema_version_ = static_cast<int>(v);
    if (create && v < kCatalogSchemaVersion) migrate(schema_version_);
  } catch (...) {
    sqlite3_close(db_);
    throw;
  }
}

Catalog::~Catalog() { sqlite3_close(db_); }

// Version 3 to 4 adds two columns. Versions 1 and 2 to 4 in one transaction: the roadmaps table is rebuilt (SQLite
// cannot alter a CHECK, nor add a NOT NULL column without a default), its rows becoming robot 'default', which becomes
// the default.
void Catalog::migrate(int from) {
  exec("BEGIN IMMEDIATE");
  try {
    {
      Statement version(db_, "PRAGMA user_version", path_);  // another builder may have migrated meanwhile
      version.step();
      from = static_cast<int>(version.integer(0));
    }
    if (from == 0) {
      exec(kCatalogSql);
    } else if (from == 3) {
      exec("ALTER TABLE roadmaps ADD COLUMN sections INTEGER NOT NULL DEFAULT 3");
      exec("ALTER TABLE roadmaps ADD COLUMN discretization_json TEXT");
    } else if (from < kCatalogSchemaVersion) {
      std::string ddl = kCatalogSql;
      const std::string head = "CREATE TABLE IF NOT EXISTS roadmaps (";
      const size_t begin = ddl.find(head), end = ddl.find(");", begin);
      if (begin == std::string::npos || end == std::string::npos)
        throw std::logic_error("catalog DDL has no roadmaps table");
      exec("CREATE TABLE roadmaps_v3 (" + ddl.substr(begin + head.size(), end + 2 - begin - head.size()));
      exec(std::string("INSERT INTO roadmaps_v3 (") + kStoredColumnsV2 + ", robot_name) SELECT " + kStoredColumnsV2 +
           ", '" + kDefaultRobotName + "' FROM roadmaps");
      exec("DROP TABLE roadmaps");
      exec("ALTER TABLE roadmaps_v3 RENAME TO roadmaps");
      exec(kCatalogSql);  // robots, settings, indexes
      schema_version_ = kCatalogSchemaVersion;
      auto rows = query("ORDER BY status = 'complete' DESC, completed_at DESC, created_at DESC LIMIT 1", nullptr);
      if (!rows.empty()) {
        std::string first_created;
        {
          Statement oldest(db_, "SELECT MIN(created_at) FROM roadmaps", path_);
          oldest.step();
          first_created = oldest.text(0);
        }
        Statement robot(db_, "INSERT INTO robots (name, description, created_at) VALUES (?, ?, ?)", path_);
        robot.bind(1, std::string(kDefaultRobotName)).bind(2, descriptionOf(rows.front())).bind(3, first_created);
        robot.step();
        Statement setting(db_, "INSERT INTO settings (key, value) VALUES ('default_robot', ?)", path_);
        setting.bind(1, std::string(kDefaultRobotName)).step();
      }
    }
    exec("PRAGMA user_version = " + std::to_string(kCatalogSchemaVersion));
    exec("COMMIT");
    schema_version_ = kCatalogSchemaVersion;
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    schema_version_ = from;
    throw;
  }
}

// A row in 'building' first, then published as a build is: a failure in between leaves a row that the
// next build marks abandoned, never a half-listed roadmap.
void Catalog::adopt(const RoadmapRecord& r) {
  beginBuild(r);
  publish(r);
  log(r.id, "warning", "recovered from " + r.directory + " after the catalog was found unreadable");
}

void Catalog::markRemoved(const std::vector<std::string>& ids) {
  exec("BEGIN IMMEDIATE");
  try {
    for (const std::string& id : ids) {
      Statement s(db_, "UPDATE roadmaps SET status = 'removed' WHERE id = ? AND status = 'complete'", path_);
      s.bind(1, id).step();
    }
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  for (const std::string& id : ids) log(id, "info", "removed by retention (roadmap-build --keep)");
}

std::string Catalog::integrityCheck() {
  Statement s(db_, "PRAGMA quick_check", path_);
  std::string out;
  while (s.step()) out += (out.empty() ? "" : "; ") + s.text(0);
  return out;
}

void Catalog::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw std::runtime_error(path_ + ": " + msg);
  }
}

void Catalog::beginBuild(const RoadmapRecord& r) {
  checkRobotName(r.robot_name);
  {
    Statement robot(db_, "INSERT OR IGNORE INTO robots (name, description, created_at) VALUES (?, ?, ?)", path_);
    robot.bind(1, r.robot_name).bind(2, descriptionOf(r)).bind(3, r.created_at).step();
  }
  Statement s(db_,
              "INSERT INTO roadmaps (id, status, directory, created_at, robot_json, samples_per_actuator, length_min, "
              "length_max, cube_size, format_version, fingerprint, threads, builder_pid, builder_host, robot_name, "
              "sections, discretization_json) VALUES (?, 'building', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
              path_);
  s.bind(1, r.id).bind(2, r.directory).bind(3, r.created_at).bind(4, robotToJson(r.robot).dump());
  const SectionSampling& first = r.disc.sections[0];
  s.bind(5, int64_t{first.samples_per_actuator}).bind(6, first.length_min).bind(7, first.length_max);
  s.bind(8, r.disc.cube_size).bind(9, int64_t{r.format_version}).bind(10, r.fingerprint);
  s.bind(11, int64_t{r.threads}).bind(12, int64_t{getpid()}).bind(13, hostName()).bind(14, r.robot_name);
  s.bind(15, int64_t{r.robot.sectionCount()}).bind(16, discretizationToJson(r.disc).dump());
  s.step();
}

void Catalog::publish(const RoadmapRecord& r) {
  exec("BEGIN IMMEDIATE");
  try {
    Statement u(
        db_,
        "UPDATE roadmaps SET status = 'complete', completed_at = ?, samples_per_section = ?, configurations = ?, "
        "nonempty_cubes = ?, bbox_min_x = ?, bbox_min_y = ?, bbox_min_z = ?, bbox_max_x = ?, bbox_max_y = ?, "
        "bbox_max_z = ?, grid_origin_x = ?, grid_origin_y = ?, grid_origin_z = ?, grid_nx = ?, grid_ny = ?, "
        "grid_nz = ?, build_seconds = ? WHERE id = ? AND status = 'building'",
        path_);
    u.bind(1, r.completed_at).bind(2, int64_t(r.samples_per_section)).bind(3, int64_t(r.configurations));
    u.bind(4, int64_t(r.nonempty_cubes));
    for (int i = 0; i < 3; ++i) u.bind(5 + i, r.bbox_min[i]).bind(8 + i, r.bbox_max[i]);
    u.bind(11, int64_t{r.grid.origin.x}).bind(12, int64_t{r.grid.origin.y}).bind(13, int64_t{r.grid.origin.z});
    u.bind(14, int64_t{r.grid.nx}).bind(15, int64_t{r.grid.ny}).bind(16, int64_t{r.grid.nz});
    u.bind(17, r.build_seconds).bind(18, r.id);
    u.step();
    if (sqlite3_changes(db_) != 1) throw std::runtime_error(path_ + ": roadmap " + r.id + " is not in status building");
    Statement robot(db_, "UPDATE robots SET description = ? WHERE name = ?", path_);
    robot.bind(1, descriptionOf(r)).bind(2, r.robot_name).step();
    for (const ShardRecord& sh : r.shards) {
      Statement s(db_,
                  "INSERT INTO shards (roadmap_id, shard_index, file_name, cube_begin, cube_end, id_count, bytes, "
                  "checksum) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                  path_);
      s.bind(1, r.id).bind(2, int64_t{sh.index}).bind(3, sh.file_name).bind(4, int64_t(sh.cube_begin));
      s.bind(5, int64_t(sh.cube_end)).bind(6, int64_t(sh.id_count)).bind(7, int64_t(sh.bytes)).bind(8, sh.checksum);
      s.step();
    }
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void Catalog::markFailed(const std::string& id, const std::string& reason) {
  Statement s(db_, "UPDATE roadmaps SET status = 'failed' WHERE id = ? AND status = 'building'", path_);
  s.bind(1, id).step();
  log(id, "error", reason);
}

void Catalog::log(const std::string& id, const std::string& level, const std::string& message) {
  Statement s(db_, "INSERT INTO build_log (roadmap_id, at, level, message) VALUES (?, ?, ?, ?)", path_);
  s.bind(1, id).bind(2, utcNow()).bind(3, level).bind(4, message).step();
}

namespace {

// A builder is gone when no process has its pid, or when its process has died and waits, a zombie, for a
// parent to reap it (a batch killed with its builds: the builds' parent is gone, and init reaps when it will).
bool builderGone(pid_t pid) {
  if (kill(pid, 0) != 0) return errno == ESRCH;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return false;
  const size_t name_end = line.rfind(')');  // the command name may hold spaces and parentheses
  if (name_end == std::string::npos || name_end + 2 >= line.size()) return false;
  const char state = line[name_end + 2];
  return state == 'Z' || state == 'X';
}

}  // namespace

int Catalog::abandonStaleBuilds() {
  std::vector<std::string> stale;
  {
    Statement s(db_, "SELECT id, builder_pid FROM roadmaps WHERE status = 'building' AND builder_host = ?", path_);
    s.bind(1, hostName());
    while (s.step()) {
      pid_t pid = static_cast<pid_t>(s.integer(1));
      if (builderGone(pid)) stale.push_back(s.text(0));
    }
  }
  for (const std::string& id : stale) {
    Statement u(db_, "UPDATE roadmaps SET status = 'abandoned' WHERE id = ? AND status = 'building'", path_);
    u.bind(1, id).step();
    log(id, "warning", "builder process gone before publication; marked abandoned");
  }
  return static_cast<int>(stale.size());
}

std::vector<RoadmapRecord> Catalog::query(const std::string& where, const std::string* param) {
  std::vector<RoadmapRecord> out;
  const std::string columns = std::string(kColumnsV2) + (hasRobots() ? ", robot_name" : ", 'default'") +
                              (schema_version_ >= 4 ? ", sections, discretization_json" : ", 3, NULL");
  Statement s(db_, "SELECT " + columns + " FROM roadmaps " + where, path_);
  if (param) s.bind(1, *param);
  while (s.step()) {
    RoadmapRecord r;
    r.id = s.text(0);
    r.status = s.text(1);
    r.directory = s.text(2);
    r.created_at = s.text(3);
    r.completed_at = s.text(4);
    try {
      r.robot = robotFromJson(nlohmann::json::parse(s.text(5)));
    } catch (const std::exception& e) {  // a damaged row is a damaged store, not a usage error
      throw std::runtime_error(path_ + ": roadmap " + r.id + ": bad robot_json: " + e.what());
    }
    SectionSampling first;
    first.samples_per_actuator = static_cast<int>(s.integer(6));
    first.length_min = s.real(7);
    first.length_max = s.real(8);
    r.disc.sections = PerSection<SectionSampling>(3, first);
    r.disc.cube_size = s.real(9);
    if (!s.isNull(31)) {
      try {
        r.disc = discretizationFromJson(nlohmann::json::parse(s.text(31)), r.robot.sectionCount(), r.disc);
      } catch (const std::exception& e) {
        throw std::runtime_error(path_ + ": roadmap " + r.id + ": bad discretization_json: " + e.what());
      }
      if (!(r.disc.sections[0] == first))  // the row's two records of section 1 disagree: a damaged row
        throw std::runtime_error(path_ + ": roadmap " + r.id +
                                 ": its samples per actuator and actuator range differ from discretization_json's "
                                 "first section");
    }
    if (s.integer(30) != r.robot.sectionCount())
      throw std::runtime_error(path_ + ": roadmap " + r.id + ": " + std::to_string(s.integer(30)) +
                               " sections, its robot_json " + std::to_string(r.robot.sectionCount()));
    r.format_version = static_cast<uint32_t>(s.integer(10));
    r.fingerprint = s.text(11);
    r.samples_per_section = s.integer(12);
    r.configurations = s.integer(13);
    r.nonempty_cubes = s.integer(14);
    for (int i = 0; i < 3; ++i) {
      r.bbox_min[i] = s.real(15 + i);
      r.bbox_max[i] = s.real(18 + i);
    }
    r.grid.origin = {static_cast<int32_t>(s.integer(21)), static_cast<int32_t>(s.integer(22)),
                     static_cast<int32_t>(s.integer(23))};
    r.grid.nx = static_cast<int32_t>(s.integer(24));
    r.grid.ny = static_cast<int32_t>(s.integer(25));
    r.grid.nz = static_cast<int32_t>(s.integer(26));
    r.build_seconds = s.real(27);
    r.threads = static_cast<int>(s.integer(28));
    r.robot_name = s.text(29);
    out.push_back(std::move(r));
  }
  for (RoadmapRecord& r : out) {
    Statement sh(db_,
                 "SELECT shard_index, file_name, cube_begin, cube_end, id_count, bytes, checksum FROM shards "
                 "WHERE roadmap_id = ? ORDER BY shard_index",
                 path_);
    sh.bind(1, r.id);
    while (sh.step()) {
      ShardRecord rec;
      rec.index = static_cast<int>(sh.integer(0));
      rec.file_name = sh.text(1);
      rec.cube_begin = sh.integer(2);
      rec.cube_end = sh.integer(3);
      rec.id_count = sh.integer(4);
      rec.bytes = sh.integer(5);
      rec.checksum = sh.text(6);
      r.shards.push_back(rec);
    }
  }
  return out;
}

std::optional<RoadmapRecord> Catalog::newestComplete() { return newestComplete(defaultRobot()); }

std::optional<RoadmapRecord> Catalog::newestComplete(const std::string& robot) {
  std::vector<RoadmapRecord> rows;
  const char* newest = "status = 'complete' ORDER BY completed_at DESC, id DESC LIMIT 1";
  if (hasRobots())
    rows = query(std::string("WHERE robot_name = ? AND ") + newest, &robot);
  else if (robot == kDefaultRobotName)
    rows = query(std::string("WHERE ") + newest, nullptr);
  if (rows.empty()) return std::nullopt;
  return rows.front();
}

std::optional<RoadmapRecord> Catalog::find(const std::string& id) {
  auto rows = query("WHERE id = ?", &id);
  if (rows.empty()) return std::nullopt;
  return rows.front();
}

std::vector<RoadmapRecord> Catalog::list() { return query("ORDER BY created_at, id", nullptr); }

std::vector<RoadmapRecord> Catalog::list(const std::string& robot) {
  if (hasRobots()) return query("WHERE robot_name = ? ORDER BY created_at, id", &robot);
  return robot == kDefaultRobotName ? list() : std::vector<RoadmapRecord>{};
}

std::vector<RobotRecord> Catalog::robots() {
  std::vector<RobotRecord> out;
  if (!hasRobots()) {  // one robot 'default' if the store has a roadmap
    auto rows = query("ORDER BY status = 'complete' DESC, completed_at DESC, created_at DESC LIMIT 1", nullptr);
    if (rows.empty()) return out;
    Statement oldest(db_, "SELECT MIN(created_at) FROM roadmaps", path_);
    oldest.step();
    out.push_back({kDefaultRobotName, descriptionOf(rows.front()), oldest.text(0)});
    return out;
  }
  Statement s(db_, "SELECT name, description, created_at FROM robots ORDER BY name", path_);
  while (s.step()) out.push_back({s.text(0), s.text(1), s.text(2)});
  return out;
}

std::optional<RobotRecord> Catalog::robot(const std::string& name) {
  for (RobotRecord& r : robots())
    if (r.name == name) return std::move(r);
  return std::nullopt;
}

std::string Catalog::defaultRobot() {
  if (!hasRobots()) return kDefaultRobotName;
  Statement s(db_, "SELECT value FROM settings WHERE key = 'default_robot'", path_);
  return s.step() ? s.text(0) : std::string(kDefaultRobotName);
}

void Catalog::setDefaultRobot(const std::string& name) {
  checkRobotName(name);
  Statement s(db_, "INSERT OR REPLACE INTO settings (key, value) VALUES ('default_robot', ?)", path_);
  s.bind(1, name).step();
}

bool Catalog::setDefaultRobotIfUnset(const std::string& name) {
  checkRobotName(name);
  Statement s(db_, "INSERT OR IGNORE INTO settings (key, value) VALUES ('default_robot', ?)", path_);
  s.bind(1, name).step();
  return sqlite3_changes(db_) == 1;
}

}  // namespace roadmap
