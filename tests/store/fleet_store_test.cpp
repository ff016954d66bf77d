// Named robots in one store (docs/spec.md 12.3): the catalog, the robot description file, the migration of
// a store written before named robots, retention per robot.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <cstdlib>
#include <fstream>

#include "roadmap/model/robot_json.h"
#include "roadmap/store/batch.h"
#include "roadmap/store/fingerprint.h"
#include "roadmap/store/maintenance.h"
#include "roadmap/store/reader.h"
#include "test_support.h"

using namespace roadmap;
using roadmap::testing::errorOf;
using roadmap::testing::scratchDir;

namespace {

BuildResult buildRobot(const std::string& store, const std::string& name, RobotDescription robot = {},
                       int samples = 6) {
  BuildOptions opt;
  opt.store_dir = store;
  opt.robot_name = name;
  opt.robot = robot;
  setSamples(opt.disc, samples);
  opt.disc.cube_size = 0.05;
  opt.threads = 2;
  return buildRoadmap(opt);
}

std::string copyFixture(const std::string& name) {
  std::string to = scratchDir(name);
  std::string cmd = "cp -a '" ROADMAP_FIXTURES "/catalog-v2-store/.' '" + to + "/'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return to;
}

int userVersion(const std::string& store) {
  sqlite3* db = nullptr;
  sqlite3_open_v2((store + "/" + kCatalogFile).c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &st, nullptr);
  sqlite3_step(st);
  int v = sqlite3_column_int(st, 0);
  sqlite3_finalize(st);
  sqlite3_close(db);
  return v;
}

void writeFile(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::trunc) << text; }

// Three robots of different section lengths and calibrations, 7 samples per actuator, 5 cm cubes.
std::vector<nlohmann::json> threeRobots() {
  nlohmann::json disc = {{"samples_per_actuator", 7}, {"cube_size", 0.05}};
  nlohmann::json a = {{"name", "short"},
                      {"L", 0.13},
                      {"r", 0.012},
                      {"ellipse", {{"a", -0.58}, {"b", 0.565}, {"c", -0.574}, {"f", 0.000526}}},
                      {"discretization", disc}};
  a["discretization"]["length_min"] = -0.034;
  a["discretization"]["length_max"] = 0.034;
  nlohmann::json b = {{"name", "standard"}, {"L", 0.15}, {"sigma", 0.003}, {"discretization", disc}};
  nlohmann::json c = {{"name", "long"},
                      {"L", 0.17},
                      {"r", 0.013},
                      {"sigma", 0.005},
                      {"gamma", 0.0524},
                      {"ellipse", {{"a", -0.572}, {"b", 0.59}, {"c", -0.579}, {"f", 0.00089}}},
                      {"discretization", disc}};
  c["discretization"]["length_min"] = -0.0444;
  c["discretization"]["length_max"] = 0.0444;
  return {a, b, c};
}

double number(const nlohmann::json& j, const char* key, double fallback) {
  return j.contains(key) ? j[key].get<double>() : fallback;
}

// Every configuration of the robot's roadmap lies in the cube of its tip, and every configuration is there
// once; the samples, ids and model are taken from the description's JSON here, not from the store.
void expectRoadmapOfDescription(const std::string& store, const nlohmann::json& d) {
  RobotDescription model;
  eachSection(model, [&](SectionGeometry& s) { s.L = number(d, "L", 0.15); });
  eachSection(model, [&](SectionGeometry& s) { s.r = number(d, "r", 0.0125); });
  eachSection(model, [&](SectionGeometry& s) { s.sigma = number(d, "sigma", 0); });
  eachSection(model, [&](SectionGeometry& s) { s.gamma = number(d, "gamma", 0); });
  const nlohmann::json e = d.value("ellipse", nlohmann::json::object());
  const double a = number(e, "a", -0.5766), b = number(e, "b", 0.5789), c = number(e, "c", -0.5766),
               f = number(e, "f", 0.0007);
  const nlohmann::json& disc = d["discretization"];
  const int n_act = disc["samples_per_actuator"].get<int>();
  const double lo = number(disc, "length_min", -0.0392), hi = number(disc, "length_max", 0.0392),
               cube = disc["cube_size"].get<double>();
  std::vector<SectionLengths> samples;  // row-major (j1, j2), kept where g >= 0 (docs/spec.md 2)
  for (int j1 = 0; j1 < n_act; ++j1)
    for (int j2 = 0; j2 < n_act; ++j2) {
      const double l1 = lo + (hi - lo) * j1 / (n_act - 1), l2 = lo + (hi - lo) * j2 / (n_act - 1);
      if (a * l1 * l1 + b * l1 * l2 + c * l2 * l2 + f >= 0) samples.push_back({l1, l2});
    }
  const uint64_t n = samples.size();
  auto record = Catalog(store, false).newestComplete(d["name"].get<std::string>());
  ASSERT_TRUE(record) << d.dump();
  auto rm = Roadmap::open(store, *record);
  ASSERT_EQ(rm->configurationCount(), n * n * n);
  EXPECT_EQ(rm->cubeSize(), cube);
  std::vector<uint8_t> seen(n * n * n, 0);
  for (uint64_t k = 0; k < rm->grid().cellCount(); ++k) {
    const CubeKey key = rm->grid().key(k);
    for (uint32_t id : rm->configsIn(key)) {
      ASSERT_LT(id, seen.size());
      ++seen[id];
      const ArmLengths lengths = {samples[id / (n * n)], samples[id / n % n], samples[id % n]};
      ASSERT_EQ(cubeOf(forwardKinematics(lengths, model).tip, cube), key) << d["name"] << " id " << id;
    }
  }
  for (size_t id = 0; id < seen.size(); ++id) ASSERT_EQ(seen[id], 1) << d["name"] << " id " << id;
}

}  // namespace

TEST(RobotName, AcceptsOnlyUrlSafeNamesAndNamesTheBadOne) {
  for (const char* good :
       {"a", "0", "arm-1", "arm_b", "x0123456789012345678901234567890123456789012345678901234567890a"})
    EXPECT_TRUE(isValidRobotName(good)) << good;
  EXPECT_EQ(std::string(64, 'a').size(), kMaxRobotNameLength);
  EXPECT_TRUE(isValidRobotName(std::string(64, 'a')));
  for (std::string bad :
       {std::string(""), std::string(65, 'a'), std::string("-arm"), std::string("_arm"), std::string("Arm"),
        std::string("arm/1"), std::string("arm 1"), std::string("arm.1"), std::string("\xc3\xa9t\xc3\xa9")})
    EXPECT_FALSE(isValidRobotName(bad)) << bad;
  EXPECT_NE(errorOf([] { checkRobotName("Arm"); }).find("robot name \"Arm\""), std::string::npos);
  // Bytes that are not printable are never echoed.
  std::string msg = errorOf([] { checkRobotName("a\x01\xff"); });
  EXPECT_NE(msg.find("robot name of 3 bytes"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\xff'), std::string::npos);
}

TEST(RobotFile, NameAndDiscretizationAreOptionalAndOverrideTheFallback) {
  NamedRobot fallback;
  fallback.name = "from-flag";
  setSamples(fallback.disc, 9);
  eachSection(fallback.robot, [&](SectionGeometry& s) { s.r = 0.011; });
  NamedRobot plain = namedRobotFromJson({{"L", 0.13}}, fallback);
  EXPECT_EQ(plain.name, "from-flag");
  EXPECT_EQ(plain.disc.sections[0].samples_per_actuator, 9);
  EXPECT_EQ(plain.robot.sections[0].L, 0.13);
  EXPECT_EQ(plain.robot.sections[0].r, 0.011);
  EXPECT_EQ(plain.robot.sections[0].ellipse.b, 0.5789);

  nlohmann::json full = {
      {"name", "arm-a"},
      {"L", 0.17},
      {"ellipse", {{"f", 0.0008}}},
      {"discretization", {{"samples_per_actuator", 12}, {"length_min", -0.03}, {"cube_size", 0.02}}}};
  NamedRobot a = namedRobotFromJson(full, fallback);
  EXPECT_EQ(a.name, "arm-a");
  EXPECT_EQ(a.robot.sections[0].ellipse.f, 0.0008);
  EXPECT_EQ(a.robot.sections[0].ellipse.a, -0.5766);
  EXPECT_EQ(a.disc.sections[0].samples_per_actuator, 12);
  EXPECT_EQ(a.disc.sections[0].length_min, -0.03);
  EXPECT_EQ(a.disc.sections[0].length_max, 0.0392);
  EXPECT_EQ(a.disc.cube_size, 0.02);
  // The canonical form reads back to the same robot, whatever the fallback.
  NamedRobot back = namedRobotFromJson(namedRobotToJson(a), NamedRobot{});
  EXPECT_EQ(namedRobotToJson(back), namedRobotToJson(a));

  auto refused = [&](const nlohmann::json& j) { return errorOf([&] { namedRobotFromJson(j, fallback); }); };
  EXPECT_NE(refused({{"name", "Arm A"}}).find("robot name \"Arm A\""), std::string::npos);
  EXPECT_NE(refused({{"name", 3}}).find("'name'"), std::string::npos);
  EXPECT_NE(refused({{"size", 3}}).find("'size'"), std::string::npos);
  EXPECT_NE(refused({{"discretization", {{"samples", 3}}}}).find("'discretization.samples'"), std::string::npos);
  EXPECT_NE(refused({{"discretization", {{"samples_per_actuator", 1}}}}).find("samples_per_actuator"),
            std::string::npos);
  EXPECT_NE(refused({{"discretization", {{"samples_per_actuator", 2.5}}}}).find("integer"), std::string::npos);
  EXPECT_NE(refused({{"discretization", {{"length_min", 0.05}}}}).find("actuator range"), std::string::npos);
  EXPECT_NE(refused({{"discretization", {{"cube_size", 2}}}}).find("cube size"), std::string::npos);
  EXPECT_NE(refused({{"L", -1}}).find("'L'"), std::string::npos);
}

TEST(Fingerprint, CoversEveryFieldThatChangesTheRoadmapButNotTheName) {
  NamedRobot base;
  const std::string fp = fingerprintHex(fingerprint(base.robot, base.disc));
  NamedRobot renamed = base;
  renamed.name = "other";
  EXPECT_EQ(fingerprintHex(fingerprint(renamed.robot, renamed.disc)), fp);
  std::vector<nlohmann::json> changes = {{{"L", 0.13}},
                                         {{"r", 0.012}},
                                         {{"sigma", 0.001}},
                                         {{"gamma", 0.1}},
                                         {{"ellipse", {{"a", -0.57}}}},
                                         {{"ellipse", {{"b", 0.57}}}},
                                         {{"ellipse", {{"c", -0.57}}}},
                                         {{"ellipse", {{"d", 0.001}}}},
                                         {{"ellipse", {{"e", 0.001}}}},
                                         {{"ellipse", {{"f", 0.0008}}}},
                                         {{"discretization", {{"samples_per_actuator", 31}}}},
                                         {{"discretization", {{"length_min", -0.039}}}},
                                         {{"discretization", {{"length_max", 0.039}}}},
                                         {{"discretization", {{"cube_size", 0.011}}}}};
  std::set<std::string> seen = {fp};
  for (const nlohmann::json& change : changes) {
    NamedRobot r = namedRobotFromJson(change, base);
    EXPECT_TRUE(seen.insert(fingerprintHex(fingerprint(r.robot, r.disc))).second) << change.dump();
  }
}

TEST(FleetCatalog, RobotsAreListedSortedAndEachHasItsOwnNewestRoadmap) {
  const std::string store = scratchDir("fleet-catalog");
  RobotDescription short_arm;
  eachSection(short_arm, [](SectionGeometry& s) { s.L = 0.13; });
  BuildResult b1 = buildRobot(store, "zeta");
  BuildResult a1 = buildRobot(store, "alpha", short_arm);
  BuildResult b2 = buildRobot(store, "zeta");
  Catalog cat(store, false);
  EXPECT_EQ(cat.schemaVersion(), 4);
  auto robots = cat.robots();
  ASSERT_EQ(robots.size(), 2u);
  EXPECT_EQ(robots[0].name, "alpha");
  EXPECT_EQ(robots[1].name, "zeta");
  NamedRobot alpha = namedRobotFromJson(nlohmann::json::parse(robots[0].description_json), NamedRobot{});
  EXPECT_EQ(alpha.name, "alpha");
  EXPECT_EQ(alpha.robot.sections[0].L, 0.13);
  EXPECT_EQ(alpha.disc.sections[0].samples_per_actuator, 6);
  EXPECT_EQ(alpha.disc.cube_size, 0.05);
  // The first robot built became the default; newestComplete() is its newest.
  EXPECT_EQ(cat.defaultRobot(), "zeta");
  EXPECT_EQ(cat.newestComplete()->id, b2.record.id);
  EXPECT_EQ(cat.newestComplete("zeta")->id, b2.record.id);
  EXPECT_EQ(cat.newestComplete("alpha")->id, a1.record.id);
  EXPECT_EQ(cat.newestComplete("alpha")->robot_name, "alpha");
  EXPECT_FALSE(cat.newestComplete("nobody"));
  EXPECT_EQ(cat.list("zeta").size(), 2u);
  EXPECT_EQ(cat.list().size(), 3u);
  EXPECT_EQ(Roadmap::openNewest(store)->id(), b2.record.id);
  EXPECT_EQ(Roadmap::openNewest(store, "alpha")->id(), a1.record.id);
  EXPECT_NE(errorOf([&] { Roadmap::openNewest(store, "nobody"); }).find("robot nobody has no complete roadmap"),
            std::string::npos);
  {
    Catalog rw(store, true);
    rw.setDefaultRobot("alpha");
    EXPECT_FALSE(rw.setDefaultRobotIfUnset("zeta"));
    EXPECT_NE(errorOf([&] { rw.setDefaultRobot("Bad Name"); }).find("robot name \"Bad Name\""), std::string::npos);
  }
  EXPECT_EQ(Catalog(store, false).defaultRobot(), "alpha");
  EXPECT_EQ(Roadmap::openNewest(store)->id(), a1.record.id);
  (void)b1;
}

TEST(FleetCatalog, ABadRobotNameIsRefusedBeforeAnythingIsWritten) {
  const std::string store = scratchDir("fleet-bad-name");
  EXPECT_NE(errorOf([&] { buildRobot(store, "Arm 1"); }).find("robot name \"Arm 1\""), std::string::npos);
  EXPECT_NE(::access((store + "/" + kCatalogFile).c_str(), F_OK), 0);
}

TEST(FleetCatalog, RetentionKeepsTheNewestOfEachRobot) {
  const std::string store = scratchDir("fleet-retention");
  RobotDescription other;
  eachSection(other, [](SectionGeometry& s) { s.L = 0.17; });
  std::vector<std::string> a, b;
  for (int k = 0; k < 3; ++k) a.push_back(buildRobot(store, "a").record.id);
  b.push_back(buildRobot(store, "b", other).record.id);
  {
    Catalog cat(store, true);
    auto notes = applyRetention(cat, store, "a", 1);
    EXPECT_EQ(notes.size(), 2u);
    EXPECT_TRUE(applyRetention(cat, store, "b", 1).empty());
  }
  Catalog cat(store, false);
  for (const RoadmapRecord& r : cat.list()) {
    const bool kept = r.id == a.back() || r.id == b.back();
    EXPECT_EQ(r.status, kept ? "complete" : "removed") << r.id;
    EXPECT_EQ(::access((store + "/" + r.directory).c_str(), F_OK) == 0, kept) << r.id;
  }
  EXPECT_EQ(cat.newestComplete("b")->id, b.back());
}

TEST(FleetCatalog, ACatalogRebuiltFromTheRoadmapDirectoriesKeepsEachRoadmapsRobot) {
  const std::string store = scratchDir("fleet-recovery");
  RobotDescription other;
  eachSection(other, [](SectionGeometry& s) { s.L = 0.13; });
  BuildResult d = buildRobot(store, "default");
  BuildResult x = buildRobot(store, "arm-x", other);
  writeFile(store + "/" + kCatalogFile, std::string(8192, 'x'));  // not a database any more
  BuildResult y = buildRobot(store, "arm-y");
  Catalog cat(store, false);
  auto robots = cat.robots();
  ASSERT_EQ(robots.size(), 3u);
  EXPECT_EQ(cat.newestComplete("default")->id, d.record.id);
  EXPECT_EQ(cat.newestComplete("arm-x")->id, x.record.id);
  EXPECT_EQ(cat.newestComplete("arm-x")->robot.sections[0].L, 0.13);
  EXPECT_EQ(cat.newestComplete("arm-y")->id, y.record.id);
  EXPECT_EQ(cat.defaultRobot(), "default");
}

namespace {

// A catalog of schema `version` holding one robot, 'default', the default.
void expectOneRobotDefault(Catalog& cat, int version) {
  EXPECT_EQ(cat.schemaVersion(), version);
  EXPECT_EQ(cat.defaultRobot(), "default");
  auto robots = cat.robots();
  ASSERT_EQ(robots.size(), 1u);
  EXPECT_EQ(robots[0].name, "default");
}

}  // namespace

TEST(FleetMigration, AVersion2StoreReadsAsRobotDefaultReadOnlyAndUnchanged) {
  const std::string store = copyFixture("fleet-v2-read");
  ASSERT_EQ(userVersion(store), 2);
  Catalog cat(store, false);
  expectOneRobotDefault(cat, 2);
  auto newest = cat.newestComplete("default");
  ASSERT_TRUE(newest);
  EXPECT_EQ(newest->robot.sections[0].L, 0.13);  // the fixture's second roadmap
  EXPECT_EQ(newest->robot_name, "default");
  EXPECT_EQ(cat.newestComplete()->id, newest->id);
  EXPECT_FALSE(cat.newestComplete("other"));
  EXPECT_EQ(Roadmap::openNewest(store)->configurationCount(), 512u);
  EXPECT_EQ(userVersion(store), 2);
}

TEST(FleetMigration, AVersion2StoreMigratesToRobotDefaultAndStillLoadsAndVerifies) {
  const std::string store = copyFixture("fleet-v2-migrate");
  std::vector<RoadmapRecord> before = Catalog(store, false).list();
  ASSERT_EQ(before.size(), 2u);
  { Catalog migrated(store, true); }
  EXPECT_EQ(userVersion(store), 4);
  Catalog cat(store, false);
  expectOneRobotDefault(cat, 4);
  auto robots = cat.robots();
  ASSERT_EQ(robots.size(), 1u);
  EXPECT_EQ(robots[0].created_at, before[0].created_at);
  NamedRobot described = namedRobotFromJson(nlohmann::json::parse(robots[0].description_json), NamedRobot{});
  EXPECT_EQ(described.robot.sections[0].L, 0.13);
  EXPECT_EQ(described.disc.sections[0].samples_per_actuator, 4);
  EXPECT_EQ(described.disc.cube_size, 0.1);
  std::vector<RoadmapRecord> after = cat.list();
  ASSERT_EQ(after.size(), before.size());
  for (size_t k = 0; k < after.size(); ++k) {
    EXPECT_EQ(after[k].id, before[k].id);
    EXPECT_EQ(after[k].robot_name, "default");
    EXPECT_EQ(after[k].status, "complete");
    EXPECT_EQ(after[k].fingerprint, before[k].fingerprint);
    ASSERT_EQ(after[k].shards.size(), before[k].shards.size());
    EXPECT_EQ(after[k].shards[0].checksum, before[k].shards[0].checksum);
    OpenOptions verify;
    verify.verify_checksums = true;
    auto rm = Roadmap::open(store, after[k], verify);
    // Each configuration lies in the cube of its tip, by forward kinematics from its lengths.
    uint64_t seen = 0;
    for (uint64_t c = 0; c < rm->grid().cellCount(); ++c)
      for (uint32_t id : rm->configsIn(rm->grid().key(c))) {
        ++seen;
        ASSERT_EQ(cubeOf(forwardKinematics(rm->lengths(id), rm->robot()).tip, rm->cubeSize()), rm->grid().key(c));
      }
    EXPECT_EQ(seen, 512u);
  }
  EXPECT_EQ(cat.newestComplete()->id, before[1].id);
  // The migrated store takes new robots beside 'default'.
  BuildResult next = buildRobot(store, "arm-b");
  Catalog again(store, false);
  EXPECT_EQ(again.robots().size(), 2u);
  EXPECT_EQ(again.defaultRobot(), "default");
  EXPECT_EQ(again.newestComplete("arm-b")->id, next.record.id);
  EXPECT_EQ(again.newestComplete()->id, before[1].id);
}

TEST(FleetMigration, AVersion1StoreMigratesInOneStepToo) {
  const std::string store = copyFixture("fleet-v1-migrate");
  // Version 1 differs only in the status CHECK (no 'removed'): the fixture's rows, relabelled version 1.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((store + "/" + kCatalogFile).c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "PRAGMA user_version = 1", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  { Catalog migrated(store, true); }
  EXPECT_EQ(userVersion(store), 4);
  Catalog cat(store, false);
  EXPECT_EQ(cat.list().size(), 2u);
  for (const RoadmapRecord& r : cat.list()) EXPECT_EQ(r.robot_name, "default");
  EXPECT_EQ(Roadmap::openNewest(store)->configurationCount(), 512u);
}

TEST(FleetBatch, BuildsEachRobotFromItsOwnDescriptionAndKeepsABrokenOneApart) {
  const std::string root = scratchDir("fleet-batch"), store = root + "/store";
  std::vector<nlohmann::json> robots = threeRobots();
  BatchOptions opt;
  opt.store_dir = store;
  for (size_t k = 0; k < robots.size(); ++k) {
    opt.sources.push_back(root + "/robot-" + std::to_string(k) + ".json");
    writeFile(opt.sources.back(), robots[k].dump());
    if (k == 0) {
      opt.sources.push_back(root + "/broken.json");
      writeFile(opt.sources.back(), "{\"name\": \"broken\", \"L\": ");
    }
  }
  opt.jobs = 2;
  opt.threads = 2;
  BatchResult first = runBatch(opt);
  ASSERT_EQ(first.items.size(), 4u);
  EXPECT_EQ(first.built, 3);
  EXPECT_EQ(first.failed, 1);
  EXPECT_EQ(first.items[1].status, "failed");
  EXPECT_NE(first.items[1].error.find("broken.json: not valid JSON"), std::string::npos) << first.items[1].error;
  for (size_t k : {0, 2, 3}) {
    EXPECT_EQ(first.items[k].status, "built") << first.items[k].error;
    EXPECT_GT(first.items[k].peak_rss_bytes, 0u);
  }
  const nlohmann::json summary = first.toJson(store);
  EXPECT_EQ(summary["robots"][1]["status"], "failed");
  EXPECT_EQ(summary["failed"], 1);

  for (const nlohmann::json& d : robots) expectRoadmapOfDescription(store, d);
  // The three roadmaps differ: fingerprints, and where the tips are.
  Catalog cat(store, false);
  std::set<std::string> fingerprints;
  std::set<double> tops;
  for (const RobotRecord& r : cat.robots()) {
    auto rec = cat.newestComplete(r.name);
    ASSERT_TRUE(rec);
    fingerprints.insert(rec->fingerprint);
    tops.insert(rec->bbox_max.z());
  }
  EXPECT_EQ(fingerprints.size(), 3u);
  EXPECT_EQ(tops.size(), 3u);
  EXPECT_EQ(cat.defaultRobot(), "short");  // the first description of the batch

  // Run again: nothing is built, the same roadmaps are found.
  BatchResult second = runBatch(opt);
  EXPECT_EQ(second.built, 0);
  EXPECT_EQ(second.skipped, 3);
  for (size_t k : {0, 2, 3}) EXPECT_EQ(second.items[k].roadmap_id, first.items[k].roadmap_id);
  EXPECT_EQ(Catalog(store, false).list().size(), 3u);

  // A shard file gone: the catalog is not trusted for that robot, which is rebuilt; the others are skipped.
  auto standard = Catalog(store, false).newestComplete("standard");
  ASSERT_EQ(std::remove((store + "/" + standard->directory + "/" + standard->shards[0].file_name).c_str()), 0);
  BatchResult third = runBatch(opt);
  EXPECT_EQ(third.built, 1);
  EXPECT_EQ(third.items[2].status, "built");
  EXPECT_NE(third.items[2].roadmap_id, standard->id);
  expectRoadmapOfDescription(store, robots[1]);
}

TEST(FleetBatch, AnEstimateBoundsTheMeasuredPeak) {
  // The estimate is what the scheduler trusts: it must not be below what a build holds.
  const std::string store = scratchDir("fleet-estimate");
  BatchOptions opt;
  opt.store_dir = store;
  nlohmann::json d = {{"name", "big"}, {"discretization", {{"samples_per_actuator", 20}, {"cube_size", 0.01}}}};
  opt.sources = {store + "-big.json"};
  writeFile(opt.sources[0], d.dump());
  opt.threads = 2;
  BatchResult r = runBatch(opt);
  ASSERT_EQ(r.built, 1) << r.items[0].error;
  EXPECT_GE(r.items[0].estimated_peak_bytes, r.items[0].peak_rss_bytes);
  EXPECT_LE(r.items[0].estimated_peak_bytes, r.items[0].peak_rss_bytes * 3);
}

TEST(RobotFile, EveryNumberHasAPhysicalRangeNamedWhenExceeded) {
  auto refused = [](const nlohmann::json& j) { return errorOf([&] { namedRobotFromJson(j, NamedRobot{}); }); };
  const std::pair<nlohmann::json, const char*> cases[] = {
      {{{"L", 1e7}}, "'L' is 1e+07, outside its physical range [0.001, 5]"},
      {{{"L", 0.0005}}, "'L'"},
      {{{"r", 2}}, "'r'"},
      {{{"sigma", 6}}, "'sigma'"},
      {{{"gamma", 7}}, "'gamma'"},
      {{{"ellipse", {{"c", -2e6}}}}, "'ellipse.c'"},
      {{{"discretization", {{"length_min", -1.5}}}}, "'discretization.length_min'"},
      {{{"discretization", {{"length_max", 1.5}}}}, "'discretization.length_max'"}};
  for (const auto& [j, field] : cases) EXPECT_NE(refused(j).find(field), std::string::npos) << j.dump();
  // The ends of each range are inside it.
  NamedRobot edge = namedRobotFromJson({{"L", 5},
                                        {"r", 1},
                                        {"sigma", 0},
                                        {"gamma", -6.283185307179586},
                                        {"ellipse", {{"a", -1e6}, {"f", 1e6}}},
                                        {"discretization", {{"length_min", -1}, {"length_max", 1}}}},
                                       NamedRobot{});
  EXPECT_EQ(edge.robot.sections[0].L, 5);
  EXPECT_EQ(edge.disc.sections[0].length_max, 1);
}

TEST(RobotFile, OnlyARegularFileOfAtMostOneMebibyteIsRead) {
  const std::string dir = scratchDir("fleet-files");
  ASSERT_EQ(::mkdir((dir + "/dir.json").c_str(), 0755), 0);
  ASSERT_EQ(::mkfifo((dir + "/pipe.json").c_str(), 0644), 0);  // no writer: a blocking read would never end
  writeFile(dir + "/big.json", "{\"L\": 0.15" + std::string(kMaxDescriptionBytes, ' ') + "}");
  writeFile(dir + "/fits.json", "{\"L\": 0.15" + std::string(kMaxDescriptionBytes - 12, ' ') + "}");
  EXPECT_NE(errorOf([&] { readDescriptionFile(dir + "/dir.json"); }).find("dir.json: a directory"), std::string::npos);
  EXPECT_NE(errorOf([&] { readDescriptionFile(dir + "/pipe.json"); }).find("pipe.json: a FIFO"), std::string::npos);
  EXPECT_NE(errorOf([&] { readDescriptionFile(dir + "/big.json"); }).find("larger than 1048576 bytes"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { readDescriptionFile(dir + "/none.json"); }).find("none.json: cannot open"),
            std::string::npos);
  EXPECT_EQ(readDescriptionFile(dir + "/fits.json")["L"], 0.15);
}

TEST(FleetBatch, ABuildBeyondTheBudgetIsRefusedNamingWhatWouldFit) {
  NamedRobot huge;
  setSamples(huge.disc, 40);
  const uint64_t budget = 1ull << 30;
  const uint64_t estimate = estimateBuildPeakBytes(huge.robot, huge.disc, 2);
  ASSERT_GT(estimate, budget);
  const std::string why = overMemoryBudget(huge.robot, huge.disc, 2, budget);
  EXPECT_NE(why.find("exceeds the memory budget 1.0 GiB"), std::string::npos) << why;
  const size_t at = why.find("at most ");
  ASSERT_NE(at, std::string::npos) << why;
  Discretization fits = huge.disc;
  const int most = std::stoi(why.substr(at + 8));
  setSamples(fits, most);
  EXPECT_LE(estimateBuildPeakBytes(huge.robot, fits, 2), budget);
  setSamples(fits, most + 1);
  EXPECT_GT(estimateBuildPeakBytes(huge.robot, fits, 2), budget);
  EXPECT_EQ(overMemoryBudget(huge.robot, Discretization{}, 2, 1ull << 40), "");
  // Sections of 5 m in cubes of 0.1 mm: the grid alone is beyond any budget, whatever the samples.
  RobotDescription wide;
  eachSection(wide, [](SectionGeometry& s) { s.L = 5; });
  Discretization fine;
  fine.cube_size = 1e-4;
  EXPECT_NE(overMemoryBudget(wide, fine, 2, budget).find("no samples per actuator fit: a larger cube_size"),
            std::string::npos);

  // In a batch: refused before it starts, as its own failure; the other robot builds.
  const std::string store = scratchDir("fleet-budget");
  BatchOptions opt;
  opt.store_dir = store;
  opt.memory_budget = budget;
  opt.threads = 2;
  opt.sources = {store + "-huge.json", store + "-small.json"};
  writeFile(opt.sources[0], R"({"name": "huge", "discretization": {"samples_per_actuator": 40}})");
  writeFile(opt.sources[1], R"({"name": "small", "discretization": {"samples_per_actuator": 6, "cube_size": 0.05}})");
  BatchResult r = runBatch(opt);
  EXPECT_EQ((std::pair<int, int>{r.built, r.failed}), (std::pair<int, int>{1, 1}));
  EXPECT_EQ(r.items[0].status, "failed");
  EXPECT_NE(r.items[0].error.find("exceeds the memory budget"), std::string::npos) << r.items[0].error;
  EXPECT_EQ(r.items[1].status, "built") << r.items[1].error;
}
