// Roadmaps of arms of 1 to 5 sections in the store: every id once, in the cube of its tip by the independent
// chain; the shard headers and catalog rows record the sections (schema/roadmap_format.md, schema/catalog.sql);
// fingerprints tell arms apart; a catalog of version 3 migrates to 4 and its roadmaps still open.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>

#include "reference_chain.h"
#include "roadmap/model/robot_json.h"
#include "roadmap/store/builder.h"
#include "roadmap/store/fingerprint.h"
#include "roadmap/store/reader.h"
#include "test_arms.h"

using namespace roadmap;
using roadmap::testing::TestArm;
using roadmap::testing::testArm;
namespace ref = roadmap::testing::reference;

namespace {

std::string scratchDir(const std::string& name) {
  const std::string dir = std::string(ROADMAP_TEST_SCRATCH) + "/" + name + "-" + std::to_string(getpid());
  const std::string cmd = "rm -rf '" + dir + "' && mkdir -p '" + dir + "'";
  if (std::system(cmd.c_str()) != 0) std::abort();
  return dir;
}

std::string copyFixture(const std::string& fixture, const std::string& name) {
  const std::string to = scratchDir(name);
  const std::string cmd = "cp -a '" ROADMAP_FIXTURES "/" + fixture + "/.' '" + to + "/' && chmod -R u+w '" + to + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return to;
}

// Rows of a query on the store's catalog, every column as text ("NULL" for null), read by SQLite alone.
std::vector<std::vector<std::string>> sql(const std::string& store, const std::string& query) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2((store + "/" + kCatalogFile).c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, query.c_str(), -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  std::vector<std::vector<std::string>> rows;
  while (st && sqlite3_step(st) == SQLITE_ROW) {
    rows.emplace_back();
    for (int c = 0; c < sqlite3_column_count(st); ++c) {
      const unsigned char* t = sqlite3_column_text(st, c);
      rows.back().push_back(t ? reinterpret_cast<const char*>(t) : "NULL");
    }
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return rows;
}
int userVersion(const std::string& store) { return std::stoi(sql(store, "PRAGMA user_version").at(0).at(0)); }

// The first 128 bytes of a shard file, read at the offsets of schema/roadmap_format.md.
struct RawHeader {
  unsigned char b[128];
  uint32_t u32(int at) const {
    uint32_t v;
    std::memcpy(&v, b + at, 4);
    return v;
  }
  uint64_t u64(int at) const {
    uint64_t v;
    std::memcpy(&v, b + at, 8);
    return v;
  }
};
RawHeader readHeader(const std::string& path) {
  RawHeader h{};
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(h.b), sizeof h.b);
  EXPECT_EQ(in.gcount(), 128) << path;
  return h;
}

struct Arm {
  std::string name;
  TestArm arm;
  uint64_t shard_ids = 1ull << 26;
};

// The arms of the suite: 1, 2, 4 and 5 sections of their own geometry (several shards for one), three sections
// sampled apart, the default arm, and three sections of equal counts but one joint of their own.
std::vector<Arm> arms() {
  std::vector<Arm> out{{"arm1", testArm(1, 16, 0.02)},
                       {"arm2", testArm(2, 10, 0.03)},
                       {"arm4", testArm(4, 5, 0.05), 4000},
                       {"arm5", testArm(5, 4, 0.06)},
                       {"arm3", testArm(3, 5, 0.05)}};
  TestArm plain;
  for (SectionSampling& s : plain.disc.sections) s.samples_per_actuator = 6;
  plain.disc.cube_size = 0.05;
  out.push_back({"default", plain});
  TestArm joint = plain;
  joint.robot.sections[1].gamma = 0.5;
  out.push_back({"joint", joint});
  return out;
}

class SectionsStore : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    store_ = scratchDir("sections-store");
    for (const Arm& a : arms()) {
      BuildOptions opt;
      opt.store_dir = store_;
      opt.robot_name = a.name;
      opt.robot = a.arm.robot;
      opt.disc = a.arm.disc;
      opt.threads = 2;
      opt.shard_ids = a.shard_ids;
      opt.notice = [](const std::string&) {};
      records_[a.name] = buildRoadmap(opt).record;
    }
  }
  static std::string store_;
  static std::map<std::string, RoadmapRecord> records_;
};
std::string SectionsStore::store_;
std::map<std::string, RoadmapRecord> SectionsStore::records_;

// Every id of the roadmap once, in the cube of its tip by the reference chain, in increasing order within each
// cube.
void expectEveryIdOnceInItsCube(const Roadmap& rm, const RobotDescription& robot, const Discretization& disc) {
  const ref::Grid grid(robot, disc);
  ASSERT_EQ(rm.configurationCount(), grid.count());
  const std::vector<ref::Vec3> tips = ref::allTips(grid, robot);
  const double d = disc.cube_size;
  std::vector<uint8_t> seen(grid.count(), 0);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (uint64_t c = 0; c < rm.grid().cellCount(); ++c) {
    const CubeKey key = rm.grid().key(c);
    int64_t previous = -1;
    for (uint32_t id : rm.configsIn(key)) {
      ASSERT_LT(id, seen.size());
      ASSERT_GT(int64_t{id}, previous) << "ids of a cube in increasing order";
      previous = id;
      ++seen[id];
      ASSERT_TRUE(ref::inCubeOf(tips[id], key, d)) << "id " << id;
      for (int a = 0; a < 3; ++a) {
        const double t = static_cast<double>(tips[id][a]);
        ASSERT_NEAR(rm.tip(id)[a], t, 1e-12) << "id " << id;
        lo[a] = std::min(lo[a], t), hi[a] = std::max(hi[a], t);
      }
      ASSERT_EQ(cubeOf(rm.tip(id), d), key) << "id " << id;
    }
  }
  for (uint64_t id = 0; id < seen.size(); ++id) ASSERT_EQ(seen[id], 1) << "id " << id;
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(rm.record().bbox_min[a], lo[a], 1e-12);
    EXPECT_NEAR(rm.record().bbox_max[a], hi[a], 1e-12);
  }
}

}  // namespace

TEST_F(SectionsStore, EveryIdOnceInTheCubeOfItsReferenceTip) {
  for (const Arm& a : arms()) {
    SCOPED_TRACE(a.name);
    auto rm = Roadmap::openNewest(store_, a.name);
    EXPECT_EQ(rm->robot().sectionCount(), a.arm.robot.sectionCount());
    expectEveryIdOnceInItsCube(*rm, a.arm.robot, a.arm.disc);
  }
  EXPECT_GT(records_["arm4"].shards.size(), 3u);
}

TEST_F(SectionsStore, ShardHeadersRecordTheSections) {
  for (const Arm& a : arms()) {
    SCOPED_TRACE(a.name);
    const RoadmapRecord& r = records_[a.name];
    const int n = a.arm.robot.sectionCount();
    std::vector<uint32_t> counts;
    for (int i = 0; i < n; ++i)
      counts.push_back(
          static_cast<uint32_t>(ref::validSamples(a.arm.robot.sections[i], a.arm.disc.sections[i]).size()));
    const bool first_format = n == 3 && counts[1] == counts[0] && counts[2] == counts[0];
    uint64_t ids = 0;
    for (const ShardRecord& s : r.shards) {
      const RawHeader h = readHeader(store_ + "/" + r.directory + "/" + s.file_name);
      EXPECT_EQ(std::string(reinterpret_cast<const char*>(h.b), 8), "CRMSHRD1");
      EXPECT_EQ(h.u32(8), 1u);
      EXPECT_EQ(h.u32(12), 0x01020304u);
      EXPECT_EQ(fingerprintHex(h.u64(16)), r.fingerprint);
      EXPECT_EQ(h.u32(24), static_cast<uint32_t>(s.index));
      EXPECT_EQ(h.u32(28), r.shards.size());
      EXPECT_EQ(h.u64(72), s.id_count);
      ids += h.u64(72);
      EXPECT_EQ(h.u32(104), counts[0]);
      EXPECT_EQ(h.u32(108), first_format ? 0u : static_cast<uint32_t>(n));
      for (int k = 0; k < 4; ++k) {
        const uint32_t expected = !first_format && k + 1 < n ? counts[k + 1] : 0;
        EXPECT_EQ(h.u32(112 + 4 * k), expected) << "section_samples[" << k << "]";
      }
    }
    EXPECT_EQ(ids, ref::Grid(a.arm.robot, a.arm.disc).count());
  }
  // The default arm keeps the bytes of the first format: section_count 0.
  EXPECT_EQ(
      readHeader(store_ + "/" + records_["default"].directory + "/" + records_["default"].shards[0].file_name).u32(108),
      0u);
}

TEST_F(SectionsStore, CatalogRowsRecordTheSectionsAndTheirSampling) {
  std::map<std::string, RoadmapRecord> listed;
  for (const RoadmapRecord& r : Catalog(store_, false).list()) listed[r.robot_name] = r;
  for (const Arm& a : arms()) {
    SCOPED_TRACE(a.name);
    ASSERT_TRUE(listed.count(a.name));
    const RoadmapRecord& r = listed[a.name];
    EXPECT_EQ(r.id, records_[a.name].id);
    EXPECT_EQ(r.robot.sections, a.arm.robot.sections);
    EXPECT_EQ(r.disc.sections, a.arm.disc.sections);
    EXPECT_EQ(r.disc.cube_size, a.arm.disc.cube_size);
    EXPECT_EQ(r.configurations, ref::Grid(a.arm.robot, a.arm.disc).count());
    // The row itself, as SQLite reads it.
    const auto rows = sql(store_,
                          "SELECT sections, discretization_json, robot_json, samples_per_actuator FROM roadmaps "
                          "WHERE robot_name = '" +
                              a.name + "'");
    ASSERT_EQ(rows.size(), 1u);
    const int n = a.arm.robot.sectionCount();
    EXPECT_EQ(rows[0][0], std::to_string(n));
    const nlohmann::json disc = nlohmann::json::parse(rows[0][1]);
    for (int i = 0; i < n; ++i) {
      const SectionSampling& s = a.arm.disc.sections[i];
      auto at = [&](const char* f) { return disc[f].is_array() ? disc[f].at(i) : disc[f]; };
      EXPECT_EQ(at("samples_per_actuator").get<int>(), s.samples_per_actuator) << "section " << i + 1;
      EXPECT_EQ(at("length_min").get<double>(), s.length_min);
      EXPECT_EQ(at("length_max").get<double>(), s.length_max);
    }
    EXPECT_EQ(disc["cube_size"].get<double>(), a.arm.disc.cube_size);
    EXPECT_EQ(rows[0][3], std::to_string(a.arm.disc.sections[0].samples_per_actuator));
    const nlohmann::json robot = nlohmann::json::parse(rows[0][2]);
    EXPECT_EQ(robot.contains("sections"), a.name != "default") << rows[0][2];
    // The robot's description names the same arm.
    const NamedRobot described =
        namedRobotFromJson(nlohmann::json::parse(Catalog(store_, false).robot(a.name)->description_json), NamedRobot{});
    EXPECT_EQ(described.robot.sections, a.arm.robot.sections);
    EXPECT_EQ(described.disc.sections, a.arm.disc.sections);
  }
}

TEST(SectionsRecovery, ACatalogRebuiltFromTheRoadmapDirectoriesKeepsEachRoadmapsSections) {
  const std::string store = scratchDir("sections-recovery");
  std::map<std::string, TestArm> built = {{"arm2", testArm(2, 6, 0.05)}, {"arm5", testArm(5, 3, 0.08)}};
  auto build = [&](const std::string& name, const TestArm& arm) {
    BuildOptions opt;
    opt.store_dir = store;
    opt.robot_name = name;
    opt.robot = arm.robot;
    opt.disc = arm.disc;
    opt.threads = 1;
    opt.notice = [](const std::string&) {};
    return buildRoadmap(opt).record;
  };
  for (const auto& [name, arm] : built) build(name, arm);
  std::ofstream(store + "/" + kCatalogFile, std::ios::trunc) << std::string(8192, 'x');  // not a database any more
  build("arm1", testArm(1, 8, 0.05));
  Catalog cat(store, false);
  for (const auto& [name, arm] : built) {
    auto r = cat.newestComplete(name);
    ASSERT_TRUE(r) << name;
    EXPECT_EQ(r->robot.sections, arm.robot.sections) << name;
    EXPECT_EQ(r->disc.sections, arm.disc.sections) << name;
    expectEveryIdOnceInItsCube(*Roadmap::open(store, *r), arm.robot, arm.disc);
  }
}

TEST(SectionsFingerprint, DiffersBetweenArmsAndKeepsTheFirstFormatsForThreeIdenticalSections) {
  std::set<uint64_t> seen;
  for (int n = 1; n <= kMaxSections; ++n) {
    const TestArm arm = testArm(n, 6);
    EXPECT_TRUE(seen.insert(fingerprint(arm.robot, arm.disc)).second) << n << " sections";
    // Every field of every section, and the order of the sections, changes it.
    for (int i = 0; i < n; ++i)
      for (int field = 0; field < 13; ++field) {
        TestArm b = arm;
        SectionGeometry& g = b.robot.sections[i];
        SectionSampling& s = b.disc.sections[i];
        double* values[] = {&g.L,         &g.r,         &g.sigma,     &g.gamma,     &g.ellipse.a,  &g.ellipse.b,
                            &g.ellipse.c, &g.ellipse.d, &g.ellipse.e, &g.ellipse.f, &s.length_min, &s.length_max};
        if (field < 12)
          *values[field] += 1e-4;
        else
          ++s.samples_per_actuator;
        EXPECT_TRUE(seen.insert(fingerprint(b.robot, b.disc)).second)
            << n << " sections, section " << i << " field " << field;
      }
    if (n > 1) {
      TestArm swapped = arm;
      std::swap(swapped.robot.sections[0], swapped.robot.sections[1]);
      std::swap(swapped.disc.sections[0], swapped.disc.sections[1]);
      EXPECT_TRUE(seen.insert(fingerprint(swapped.robot, swapped.disc)).second) << n << " sections swapped";
    }
  }
  // Three identical sections: the fingerprints of stores written before any other arm existed (fixtures).
  for (const char* fixture : {"catalog-v2-store", "catalog-v3-store"})
    for (const RoadmapRecord& r : Catalog(std::string(ROADMAP_FIXTURES) + "/" + fixture, false).list()) {
      EXPECT_EQ(r.robot.sectionCount(), 3);
      EXPECT_EQ(fingerprintHex(fingerprint(r.robot, r.disc)), r.fingerprint) << fixture << " " << r.id;
    }
}

namespace {

// The v3 fixture's arms as tests/fixtures/README.md describes them, written out here (not read from the store).
std::map<std::string, TestArm> fixtureV3Arms() {
  TestArm plain;
  for (SectionSampling& s : plain.disc.sections) s.samples_per_actuator = 4;
  plain.disc.cube_size = 0.1;
  TestArm jointed;
  for (SectionGeometry& g : jointed.robot.sections) g.L = 0.13, g.sigma = 0.01, g.gamma = 0.2;
  for (SectionSampling& s : jointed.disc.sections)
    s.samples_per_actuator = 5, s.length_min = -0.035, s.length_max = 0.037;
  jointed.disc.cube_size = 0.08;
  return {{"default", plain}, {"jointed", jointed}};
}

}  // namespace

TEST(SectionsMigration, AVersion3CatalogReadsAsThreeSectionArmsWithoutBeingChanged) {
  const std::string store = copyFixture("catalog-v3-store", "sections-v3-read");
  ASSERT_EQ(userVersion(store), 3);
  Catalog cat(store, false);
  EXPECT_EQ(cat.schemaVersion(), 3);
  const auto arms = fixtureV3Arms();
  for (const auto& [name, arm] : arms) {
    auto r = cat.newestComplete(name);
    ASSERT_TRUE(r) << name;
    EXPECT_EQ(r->robot.sections, arm.robot.sections) << name;
    EXPECT_EQ(r->disc.sections, arm.disc.sections) << name;
    expectEveryIdOnceInItsCube(*Roadmap::open(store, *r), arm.robot, arm.disc);
  }
  EXPECT_EQ(userVersion(store), 3);
}

TEST(SectionsMigration, AVersion3CatalogMigratesToVersion4AndItsRoadmapsStillOpen) {
  const std::string store = copyFixture("catalog-v3-store", "sections-v3-migrate");
  const std::vector<RoadmapRecord> before = Catalog(store, false).list();
  ASSERT_EQ(before.size(), 2u);
  { Catalog migrated(store, true); }
  EXPECT_EQ(userVersion(store), 4);
  std::set<std::string> columns;
  for (const auto& row : sql(store, "PRAGMA table_info(roadmaps)")) columns.insert(row.at(1));
  EXPECT_TRUE(columns.count("sections"));
  EXPECT_TRUE(columns.count("discretization_json"));
  for (const auto& row : sql(store, "SELECT sections, discretization_json FROM roadmaps")) {
    EXPECT_EQ(row[0], "3");
    EXPECT_EQ(row[1], "NULL");
  }
  Catalog cat(store, false);
  EXPECT_EQ(cat.schemaVersion(), 4);
  const std::vector<RoadmapRecord> after = cat.list();
  ASSERT_EQ(after.size(), before.size());
  const auto arms = fixtureV3Arms();
  for (size_t k = 0; k < after.size(); ++k) {
    SCOPED_TRACE(after[k].robot_name);
    EXPECT_EQ(after[k].id, before[k].id);
    EXPECT_EQ(after[k].fingerprint, before[k].fingerprint);
    const TestArm& arm = arms.at(after[k].robot_name);
    EXPECT_EQ(after[k].robot.sections, arm.robot.sections);
    EXPECT_EQ(after[k].disc.sections, arm.disc.sections);
    OpenOptions verify;
    verify.verify_checksums = true;
    expectEveryIdOnceInItsCube(*Roadmap::open(store, after[k], verify), arm.robot, arm.disc);
  }
  // The migrated store takes an arm of another number of sections beside them.
  const TestArm two = testArm(2, 6, 0.05);
  BuildOptions opt;
  opt.store_dir = store;
  opt.robot_name = "two";
  opt.robot = two.robot;
  opt.disc = two.disc;
  opt.threads = 1;
  opt.notice = [](const std::string&) {};
  buildRoadmap(opt);
  EXPECT_EQ(sql(store, "SELECT sections FROM roadmaps WHERE robot_name = 'two'").at(0).at(0), "2");
  expectEveryIdOnceInItsCube(*Roadmap::openNewest(store, "two"), two.robot, two.disc);
  for (const auto& [name, arm] : arms)
    EXPECT_EQ(Roadmap::openNewest(store, name)->configurationCount(), ref::Grid(arm.robot, arm.disc).count());
}

TEST(SectionsMigration, AVersion2CatalogMigratesToVersion4InOneStep) {
  const std::string store = copyFixture("catalog-v2-store", "sections-v2-migrate");
  ASSERT_EQ(userVersion(store), 2);
  { Catalog migrated(store, true); }
  EXPECT_EQ(userVersion(store), 4);
  const auto rows = sql(store, "SELECT sections, discretization_json, robot_name FROM roadmaps");
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& row : rows) EXPECT_EQ(row, (std::vector<std::string>{"3", "NULL", "default"}));
  for (const RoadmapRecord& r : Catalog(store, false).list()) {
    EXPECT_EQ(r.disc.sections.size(), 3);
    EXPECT_EQ(r.disc.sections[2].samples_per_actuator, 4);
    EXPECT_EQ(Roadmap::open(store, r)->configurationCount(), 512u);
  }
}
