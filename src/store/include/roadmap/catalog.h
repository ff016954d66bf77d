// The SQLite catalog of a roadmap store (DDL: schema/catalog.sql).
// One Catalog per thread; SQLite serializes writers across processes.
// Readers open it read-only, so a store may live on a read-only volume.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "roadmap/cube.h"
#include "roadmap/robot.h"

struct sqlite3;

namespace roadmap {

constexpr const char* kCatalogFile = "catalog.sqlite";  // in the store directory

struct ShardRecord {
  int index = 0;
  std::string file_name;
  uint64_t cube_begin = 0, cube_end = 0, id_count = 0, bytes = 0;
  std::string checksum;
};

struct RoadmapRecord {
  std::string id, status, directory, created_at, completed_at;
  RobotDescription robot;
  Discretization disc;
  std::string fingerprint;
  uint32_t format_version = 0;
  uint64_t samples_per_section = 0, configurations = 0, nonempty_cubes = 0;
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero(), bbox_max = Eigen::Vector3d::Zero();
  CubeGrid grid;
  double build_seconds = 0;
  int threads = 0;
  std::vector<ShardRecord> shards;
};

class Catalog {
 public:
  // Opens DIR/catalog.sqlite: read-only, or with create read-write, making the store
  // and schema if missing.
  // Throws std::runtime_error naming the file on failure or on a schema version mismatch.
  Catalog(const std::string& store_dir, bool create);
  ~Catalog();
  Catalog(const Catalog&) = delete;
  Catalog& operator=(const Catalog&) = delete;

  // Registers a build in status 'building'; returns nothing, the record's id is used.
  void beginBuild(const RoadmapRecord& record);
  // One transaction: status 'complete', counts, bounding box and shard rows.
  void publish(const RoadmapRecord& record);
  void markFailed(const std::string& id, const std::string& reason);
  void log(const std::string& id, const std::string& level, const std::string& message);
  // Marks 'building' rows of this host whose builder process is gone as 'abandoned'.
  int abandonStaleBuilds();

  std::optional<RoadmapRecord> newestComplete();
  std::optional<RoadmapRecord> find(const std::string& id);
  std::vector<RoadmapRecord> list();

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
  void exec(const std::string& sql);
  std::vector<RoadmapRecord> query(const std::string& where, const std::string* param);
};

}  // namespace roadmap
