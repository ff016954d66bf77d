// The catalog of a tiny store, damaged by the input, read as the server reads it: the robots, the
// default robot, each robot's newest complete roadmap, then that roadmap mapped (checksums verified and
// not) and its cubes read. The input is a list of edits: a column of a table set to a value of any type
// (SQLite keeps what it is given), the schema version, the shard rows deleted, or bytes of the file
// overwritten. Only std::runtime_error (StoreDamaged among them) is expected.
// max_len: 1024
#include <fuzzer/FuzzedDataProvider.h>
#include <sqlite3.h>

#include <vector>

#include "format.h"
#include "fuzz_support.h"
#include "roadmap/store/catalog.h"

namespace {

using roadmap::fuzz::finding;

struct Table {
  const char* name;
  std::vector<const char*> columns;
};

const Table kTables[] = {
    {"roadmaps",
     {"id",
      "status",
      "directory",
      "created_at",
      "completed_at",
      "robot_json",
      "samples_per_actuator",
      "length_min",
      "length_max",
      "cube_size",
      "format_version",
      "fingerprint",
      "samples_per_section",
      "configurations",
      "nonempty_cubes",
      "bbox_min_x",
      "bbox_min_y",
      "bbox_min_z",
      "bbox_max_x",
      "bbox_max_y",
      "bbox_max_z",
      "grid_origin_x",
      "grid_origin_y",
      "grid_origin_z",
      "grid_nx",
      "grid_ny",
      "grid_nz",
      "build_seconds",
      "threads",
      "robot_name",
      "sections",
      "discretization_json"}},
    {"shards", {"roadmap_id", "shard_index", "file_name", "cube_begin", "cube_end", "id_count", "bytes", "checksum"}},
    {"robots", {"name", "description", "created_at"}},
    {"settings", {"key", "value"}},
};

void bindValue(sqlite3_stmt* s, FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange(0, 4)) {
    case 0:
      sqlite3_bind_null(s, 1);
      break;
    case 1:
      sqlite3_bind_int64(s, 1, in.ConsumeIntegral<int64_t>());
      break;
    case 2:
      sqlite3_bind_double(s, 1, in.ConsumeFloatingPoint<double>());
      break;
    case 3: {
      std::string t = in.ConsumeRandomLengthString(256);
      sqlite3_bind_text(s, 1, t.data(), static_cast<int>(t.size()), SQLITE_TRANSIENT);
      break;
    }
    default: {
      std::string b = in.ConsumeRandomLengthString(64);
      sqlite3_bind_blob(s, 1, b.data(), static_cast<int>(b.size()), SQLITE_TRANSIENT);
    }
  }
}

// Applies the SQL edits; returns the byte patches (offset, byte) to apply to the file afterwards.
std::vector<std::pair<uint16_t, uint8_t>> edit(const std::string& path, FuzzedDataProvider& in) {
  std::vector<std::pair<uint16_t, uint8_t>> patches;
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) finding("cannot open the copy");
  while (in.remaining_bytes() > 0) {
    const int op = in.ConsumeIntegralInRange(0, 7);
    std::string sql;
    if (op <= 3) {
      const Table& t = kTables[op];
      const char* column = t.columns[in.ConsumeIntegralInRange<size_t>(0, t.columns.size() - 1)];
      sql = std::string("UPDATE ") + t.name + " SET " + column + " = ?";
    } else if (op == 4) {
      sql = "PRAGMA user_version = " + std::to_string(in.ConsumeIntegralInRange(-1, 4));
    } else if (op == 5) {
      sql = "DELETE FROM shards WHERE shard_index = " + std::to_string(in.ConsumeIntegralInRange(0, 1));
    } else {
      const uint16_t offset = in.ConsumeIntegral<uint16_t>();
      patches.push_back({offset, in.ConsumeIntegral<uint8_t>()});
      continue;
    }
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) finding("cannot prepare " + sql);
    if (op <= 3) bindValue(s, in);
    sqlite3_step(s);  // a constraint may refuse the edit: then the catalog stays as it was
    sqlite3_finalize(s);
  }
  sqlite3_close(db);
  return patches;
}

void openAndTouch(const std::string& store, const roadmap::RoadmapRecord& record, bool verify) {
  roadmap::OpenOptions opts;
  opts.verify_checksums = verify;
  opts.threads = 1;
  roadmap::fuzz::touchRoadmap(*roadmap::Roadmap::open(store, record, opts));
}

void readAsTheServer(const std::string& store) {
  roadmap::Catalog catalog(store, false);
  (void)catalog.defaultRobot();
  (void)catalog.newestComplete();
  for (const roadmap::RobotRecord& robot : catalog.robots()) {
    auto record = catalog.newestComplete(robot.name);
    if (!record) continue;
    for (bool verify : {true, false}) {
      try {
        openAndTouch(store, *record, verify);
      } catch (const std::runtime_error&) {}
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string built;
  roadmap::fuzz::tinyStore(4, 0.1, &built);
  // The copy shares the built roadmap's files (read-only here) and gets a fresh catalog each time.
  static const std::string store = [&] {
    std::string s = roadmap::fuzz::tempDir("catalog");
    std::filesystem::create_directory_symlink(built + "/" + roadmap::kRoadmapsDir, s + "/" + roadmap::kRoadmapsDir);
    return s;
  }();
  const std::string path = store + "/" + roadmap::kCatalogFile;
  std::filesystem::copy_file(built + "/" + roadmap::kCatalogFile, path,
                             std::filesystem::copy_options::overwrite_existing);
  FuzzedDataProvider in(data, size);
  auto patches = edit(path, in);
  if (!patches.empty()) {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    const auto length = std::filesystem::file_size(path);
    for (auto [offset, byte] : patches) {
      f.seekp(static_cast<std::streamoff>(offset % length));
      f.put(static_cast<char>(byte));
    }
  }
  try {
    readAsTheServer(store);
  } catch (const std::runtime_error&) {
  } catch (const std::exception& e) {
    finding(std::string("not a runtime_error: ") + e.what());
  }
  return 0;
}
