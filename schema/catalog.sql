-- Catalog of a roadmap store: DIR/catalog.sqlite. Schema version = PRAGMA user_version (4).
-- Version 2 adds status 'removed' (a complete roadmap deleted by retention, roadmap-build --keep).
-- Version 3 adds named robots (docs/spec.md 12.3): table robots, roadmaps.robot_name, setting default_robot.
-- A builder migrates a version 1 or 2 catalog in one transaction, its roadmaps becoming robot 'default'
-- (then the default robot); readers read versions 1 to 4, an older one as the single robot 'default'.
-- Version 4 adds arms of 1 to 5 sections: roadmaps.sections and roadmaps.discretization_json (a version 3
-- catalog gains both columns, its rows being three-section arms sampled as their scalar columns say).
-- A roadmap is served only when status = 'complete'; that update and its shard rows
-- are written in one transaction after the shard directory has been synced and renamed.
CREATE TABLE IF NOT EXISTS roadmaps (
  id                   TEXT PRIMARY KEY,
  status               TEXT NOT NULL CHECK (status IN ('building', 'complete', 'failed', 'abandoned', 'removed')),
  directory            TEXT NOT NULL,          -- relative to the store: roadmaps/<id>
  created_at           TEXT NOT NULL,          -- UTC, ISO 8601
  completed_at         TEXT,
  robot_json           TEXT NOT NULL,          -- the robot description, canonical JSON
  samples_per_actuator INTEGER NOT NULL,         -- section 1's (so are length_min, length_max)
  length_min           REAL NOT NULL,
  length_max           REAL NOT NULL,
  cube_size            REAL NOT NULL,
  format_version       INTEGER NOT NULL,
  fingerprint          TEXT NOT NULL,          -- 16 hex digits, as in every shard header
  samples_per_section  INTEGER,
  configurations       INTEGER,
  nonempty_cubes       INTEGER,
  bbox_min_x REAL, bbox_min_y REAL, bbox_min_z REAL,   -- tips' bounding box, metres
  bbox_max_x REAL, bbox_max_y REAL, bbox_max_z REAL,
  grid_origin_x INTEGER, grid_origin_y INTEGER, grid_origin_z INTEGER,
  grid_nx INTEGER, grid_ny INTEGER, grid_nz INTEGER,
  build_seconds        REAL,
  threads              INTEGER,
  builder_pid          INTEGER NOT NULL,
  builder_host         TEXT NOT NULL,
  robot_name           TEXT NOT NULL REFERENCES robots(name),
  sections             INTEGER NOT NULL DEFAULT 3,   -- the arm's sections, 1 to 5
  discretization_json  TEXT                          -- every section's sampling, as robot.schema.json writes it,
                                                     -- or NULL: the scalar columns above for each of 3 sections
);

-- A robot is listed from its first build on; description is the robot description (schema/robot.schema.json,
-- canonical JSON, with its name and discretization) of its newest published roadmap, else of its first build.
CREATE TABLE IF NOT EXISTS robots (
  name        TEXT PRIMARY KEY,                -- 1-64 of [a-z0-9_-], starting with a letter or digit
  description TEXT NOT NULL,
  created_at  TEXT NOT NULL                    -- UTC, ISO 8601
);

-- Store settings; key 'default_robot': the robot the unprefixed routes serve.
CREATE TABLE IF NOT EXISTS settings (
  key   TEXT PRIMARY KEY,
  value TEXT NOT NULL
);

CREATE TABLE IF NOT EXISTS shards (
  roadmap_id  TEXT NOT NULL REFERENCES roadmaps(id),
  shard_index INTEGER NOT NULL,
  file_name   TEXT NOT NULL,                   -- relative to the roadmap directory
  cube_begin  INTEGER NOT NULL,
  cube_end    INTEGER NOT NULL,
  id_count    INTEGER NOT NULL,
  bytes       INTEGER NOT NULL,
  checksum    TEXT NOT NULL,                   -- 16 hex digits, hash of the whole file
  PRIMARY KEY (roadmap_id, shard_index)
);

CREATE TABLE IF NOT EXISTS build_log (
  roadmap_id TEXT NOT NULL,
  at         TEXT NOT NULL,
  level      TEXT NOT NULL CHECK (level IN ('info', 'warning', 'error')),
  message    TEXT NOT NULL
);

CREATE INDEX IF NOT EXISTS roadmaps_by_status ON roadmaps (status, completed_at);
CREATE INDEX IF NOT EXISTS roadmaps_by_robot ON roadmaps (robot_name, status, completed_at);
