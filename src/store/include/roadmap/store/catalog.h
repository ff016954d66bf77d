// The SQLite catalog of a roadmap store (DDL: schema/catalog.sql): the roadmap versions of named robots
// (docs/spec.md 6, 12.3). One Catalog per thread; SQLite serializes writers across processes.
// Readers open it read-only, so a store may live on a read-only volume.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "roadmap/model/cube.h"
#include "roadmap/model/robot.h"

struct sqlite3;

namespace roadmap {

constexpr const char* kCatalogFile = "catalog.sqlite";  // in the store directory

struct ShardRecord {
  int index = 0;
  std::string file_name;
  uint64_t cube_begin = 0, cube_end = 0, id_count = 0, bytes = 0;
  std::string checksum;
};

struct RobotRecord {
  std::string name;
  std::string description_json;  // schema/robot.schema.json, canonical: name, model and discretization
  std::string created_at;        // UTC, ISO 8601
};

struct RoadmapRecord {
  std::string id, status, directory, created_at, completed_at;
  std::string robot_name = kDefaultRobotName;  // every roadmap belongs to one robot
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
  // and schema if missing and migrating a version 1 or 2 catalog (one transaction).
  // Read-only, a version 1 or 2 catalog reads as the single robot 'default'.
  // Throws std::runtime_error naming the file on failure or on a schema version mismatch.
  Catalog(const std::string& store_dir, bool create);
  ~Catalog();
  Catalog(const Catalog&) = delete;
  Catalog& operator=(const Catalog&) = delete;

  // Registers a build in status 'building', and its robot (record.robot_name, checked) if new.
  void beginBuild(const RoadmapRecord& record);
  // One transaction: status 'complete', counts, bounding box and shard rows; the robot's description
  // becomes this roadmap's.
  void publish(const RoadmapRecord& record);
  void markFailed(const std::string& id, const std::string& reason);
  void log(const std::string& id, const std::string& level, const std::string& message);
  // Marks 'building' rows of this host whose builder process is gone as 'abandoned'.
  int abandonStaleBuilds();
  // Inserts a complete roadmap found on disk (catalog recovery), with its shard rows, in one transaction.
  void adopt(const RoadmapRecord& record);
  // One transaction: these complete roadmaps become 'removed' (their files are deleted after it).
  void markRemoved(const std::vector<std::string>& ids);
  // SQLite's own integrity check; "ok" when the file is sound.
  std::string integrityCheck();

  // The default robot's newest complete roadmap (the one the unprefixed routes serve).
  std::optional<RoadmapRecord> newestComplete();
  // This robot's newest complete roadmap; nothing for an unknown robot.
  std::optional<RoadmapRecord> newestComplete(const std::string& robot);
  std::optional<RoadmapRecord> find(const std::string& id);
  std::vector<RoadmapRecord> list();                          // every roadmap, oldest first
  std::vector<RoadmapRecord> list(const std::string& robot);  // this robot's, oldest first

  // The store's robots, sorted by name.
  std::vector<RobotRecord> robots();
  std::optional<RobotRecord> robot(const std::string& name);
  // The setting default_robot; 'default' when the store has none (a new or version 1-2 store).
  std::string defaultRobot();
  // Sets default_robot (a valid name, checked; the robot need not have a roadmap yet).
  void setDefaultRobot(const std::string& name);
  // Sets default_robot only if the store has none; returns whether it did.
  bool setDefaultRobotIfUnset(const std::string& name);
  // PRAGMA user_version as read at open (a writer's is kCatalogSchemaVersion after migration).
  int schemaVersion() const { return schema_version_; }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
  int schema_version_ = 0;
  bool hasRobots() const { return schema_version_ >= 3; }  // else: one robot 'default', read-only
  void exec(const std::string& sql);
  void migrate(int from);
  std::vector<RoadmapRecord> query(const std::string& where, const std::string* param);
};

}  // namespace roadmap
