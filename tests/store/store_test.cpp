#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "format.h"  // the store's private on-disk layout: these tests damage files on purpose
#include "roadmap/model/robot_json.h"
#include "roadmap/store/fingerprint.h"
#include "roadmap/store/reader.h"
#include "test_support.h"

using namespace roadmap;
using roadmap::testing::buildSmall;
using roadmap::testing::errorOf;
using roadmap::testing::scratchDir;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void spit(const std::string& path, const std::string& bytes) {
  ::chmod(path.c_str(), 0644);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}
// Copies a store so a test may damage the copy.
std::string copyStore(const std::string& from, const std::string& name) {
  std::string to = scratchDir(name);
  std::string cmd = "cp -a '" + from + "/.' '" + to + "/'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return to;
}

}  // namespace

TEST(Store, EveryConfigurationIsInExactlyTheCubeOfItsTip) {
  std::string store = scratchDir("exhaustive");
  BuildResult built = buildSmall(store, 8);
  auto rm = Roadmap::openNewest(store);
  const SampleSet& samples = rm->samples();
  ASSERT_EQ(rm->configurationCount(), samples.configurationCount());
  std::vector<int> seen(samples.configurationCount(), 0);
  uint64_t nonempty = 0;
  const CubeGrid& g = rm->grid();
  for (uint64_t c = 0; c < g.cellCount(); ++c) {
    CubeKey key = g.key(c);
    IdSpan ids = rm->configsIn(key);
    nonempty += !ids.empty();
    uint32_t prev = 0;
    for (const uint32_t* it = ids.begin(); it != ids.end(); ++it) {
      ASSERT_LT(*it, samples.configurationCount());
      if (it != ids.begin()) {
        ASSERT_GT(*it, prev) << "ids of a cube must increase";
      }
      prev = *it;
      ++seen[*it];
      // Independent of the builder's enumeration: forward kinematics from the lengths.
      Eigen::Vector3d tip = forwardKinematics(rm->lengths(*it), rm->robot()).tip;
      ASSERT_EQ(cubeOf(tip, rm->cubeSize()), key) << "id " << *it;
    }
  }
  for (size_t id = 0; id < seen.size(); ++id) ASSERT_EQ(seen[id], 1) << "id " << id;
  EXPECT_EQ(nonempty, built.record.nonempty_cubes);
  // Outside the grid there is nothing.
  EXPECT_TRUE(rm->configsIn({g.origin.x - 1, g.origin.y, g.origin.z}).empty());
  EXPECT_TRUE(rm->configsIn({g.origin.x, g.origin.y, g.origin.z + g.nz}).empty());
}

TEST(Store, ShardBoundariesDoNotChangeWhatACubeHolds) {
  std::string one = scratchDir("one-shard"), many = scratchDir("many-shards");
  buildSmall(one, 8);
  BuildResult b = buildSmall(many, 8, 2, 500);
  ASSERT_GT(b.record.shards.size(), 50u);
  for (const ShardRecord& s : b.record.shards) EXPECT_TRUE(s.id_count <= 500 || s.cube_end - s.cube_begin == 1);
  auto a = Roadmap::openNewest(one), m = Roadmap::openNewest(many);
  ASSERT_EQ(a->grid().cellCount(), m->grid().cellCount());
  for (uint64_t c = 0; c < a->grid().cellCount(); ++c) {
    IdSpan x = a->configsIn(a->grid().key(c)), y = m->configsIn(m->grid().key(c));
    ASSERT_EQ(std::vector<uint32_t>(x.begin(), x.end()), std::vector<uint32_t>(y.begin(), y.end())) << c;
  }
}

TEST(Store, OneAndTwoThreadsGiveByteIdenticalShards) {
  std::string s1 = scratchDir("threads1"), s2 = scratchDir("threads2");
  BuildResult a = buildSmall(s1, 12, 1, 20000), b = buildSmall(s2, 12, 2, 20000);
  ASSERT_EQ(a.record.shards.size(), b.record.shards.size());
  ASSERT_GT(a.record.shards.size(), 1u);
  for (size_t k = 0; k < a.record.shards.size(); ++k) {
    std::string fa = slurp(s1 + "/" + a.record.directory + "/" + a.record.shards[k].file_name);
    std::string fb = slurp(s2 + "/" + b.record.directory + "/" + b.record.shards[k].file_name);
    ASSERT_FALSE(fa.empty());
    EXPECT_TRUE(fa == fb) << "shard " << k << " differs";
    EXPECT_EQ(a.record.shards[k].checksum, b.record.shards[k].checksum);
  }
}

class DamagedStore : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    pristine_ = new std::string(scratchDir("pristine"));
    buildSmall(*pristine_, 8, 2, 10000);
  }
  static std::string* pristine_;
  std::string store_, shard_, named_;  // named_: the shard as errors name it, relative to the store
  void SetUp() override {
    store_ = copyStore(*pristine_, ::testing::UnitTest::GetInstance()->current_test_info()->name());
    auto rec = Catalog(store_, false).newestComplete();
    named_ = rec->directory + "/" + rec->shards[1].file_name;
    shard_ = store_ + "/" + named_;
  }
  std::string openError(bool verify = true) {
    OpenOptions o;
    o.verify_checksums = verify;
    return errorOf([&] { Roadmap::openNewest(store_, o); });
  }
  // The error names the shard relative to the store (not by its path) and says `why`.
  void expectNamesTheShard(const std::string& e, const std::string& why) {
    EXPECT_NE(e.find(named_), std::string::npos) << e;
    EXPECT_EQ(e.find(store_ + "/roadmaps"), std::string::npos) << e;
    EXPECT_NE(e.find(why), std::string::npos) << e;
  }
};
std::string* DamagedStore::pristine_ = nullptr;

TEST_F(DamagedStore, PristineCopyOpens) { EXPECT_EQ(openError(), ""); }

TEST_F(DamagedStore, FingerprintMismatchIsRefusedNamingTheFile) {
  std::string bytes = slurp(shard_);
  bytes[16] ^= 0x5a;
  spit(shard_, bytes);
  std::string e = openError(false);
  expectNamesTheShard(e, "fingerprint");
}

TEST_F(DamagedStore, TruncatedFileIsRefused) {
  std::string bytes = slurp(shard_);
  spit(shard_, bytes.substr(0, bytes.size() - 4));
  std::string e = openError(false);
  expectNamesTheShard(e, "truncated");
  spit(shard_, bytes.substr(0, 100));
  EXPECT_NE(openError(false).find("smaller than the 128-byte header"), std::string::npos);
}

TEST_F(DamagedStore, BadMagicAndVersionAreRefused) {
  std::string bytes = slurp(shard_);
  std::string v = bytes;
  v[8] = 2;
  spit(shard_, v);
  EXPECT_NE(openError(false).find("format version 2, this program reads 1"), std::string::npos) << openError(false);
  v = bytes;
  v[0] = 'X';
  spit(shard_, v);
  EXPECT_NE(openError(false).find("bad magic"), std::string::npos);
}

TEST_F(DamagedStore, CorruptIdIsCaughtByTheChecksum) {
  std::string bytes = slurp(shard_);
  bytes[bytes.size() - 3] ^= 1;
  spit(shard_, bytes);
  std::string e = openError(true);
  expectNamesTheShard(e, "checksum");
}

TEST_F(DamagedStore, MissingShardIsRefused) {
  ASSERT_EQ(::unlink(shard_.c_str()), 0);
  std::string e = openError();
  expectNamesTheShard(e, "");
}

TEST(Store, KilledBuildLeavesCompleteRoadmapsIntactAndIsNeverLoaded) {
  std::string store = scratchDir("killed");
  BuildResult first = buildSmall(store, 8);
  // A build big enough to be killed midway (about a second of work).
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(ROADMAP_BUILD_EXE, ROADMAP_BUILD_EXE, "--out", store.c_str(), "--samples", "24", "--threads", "1",
          "--shard-ids", "1000000", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until the killed build is registered and writing, then SIGKILL it.
  std::string tmp_prefix = store + "/roadmaps/.tmp-";
  bool started = false;
  for (int i = 0; i < 400 && !started; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    for (const auto& r : Catalog(store, false).list()) started |= r.status == "building";
  }
  ASSERT_TRUE(started);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the build finished before it could be killed";

  {
    Catalog cat(store, false);
    auto newest = cat.newestComplete();
    ASSERT_TRUE(newest);
    EXPECT_EQ(newest->id, first.record.id);
    int building = 0;
    for (const auto& r : cat.list()) building += r.status == "building";
    EXPECT_EQ(building, 1);
  }
  auto rm = Roadmap::openNewest(store);  // checksums verified
  EXPECT_EQ(rm->id(), first.record.id);

  // The next build abandons the dead one, removes its files and publishes a new version.
  BuildResult next = buildSmall(store, 8);
  Catalog cat(store, false);
  for (const auto& r : cat.list())
    if (r.id != first.record.id && r.id != next.record.id) {
      EXPECT_EQ(r.status, "abandoned");
      EXPECT_NE(::access((store + "/" + r.directory).c_str(), F_OK), 0);
      EXPECT_NE(::access((store + "/roadmaps/.tmp-" + r.id).c_str(), F_OK), 0);
    }
  EXPECT_EQ(cat.newestComplete()->id, next.record.id);
  EXPECT_EQ(Roadmap::openNewest(store)->id(), next.record.id);
  EXPECT_EQ(Roadmap::open(store, *cat.find(first.record.id))->id(), first.record.id);
}

TEST(Store, CatalogRecordsTheRoadmap) {
  std::string store = scratchDir("catalog");
  BuildResult b = buildSmall(store, 8);
  Catalog cat(store, false);
  auto r = cat.find(b.record.id);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, "complete");
  EXPECT_EQ(r->configurations, 34u * 34 * 34);
  EXPECT_EQ(r->samples_per_section, 34u);
  EXPECT_EQ(r->fingerprint, fingerprintHex(fingerprint(RobotDescription{}, r->disc)));
  EXPECT_EQ(r->shards.size(), b.record.shards.size());
  EXPECT_EQ(r->disc.sections[0].samples_per_actuator, 8);
  // A different discretization has a different fingerprint.
  Discretization other = r->disc;
  other.cube_size = 0.02;
  EXPECT_NE(fingerprint(RobotDescription{}, other), fingerprint(RobotDescription{}, r->disc));
}

TEST(Store, BadInputsAreRefusedWithClearErrors) {
  EXPECT_NE(errorOf([] { robotFromJson(nlohmann::json::parse(R"({"L": -1})")); }).find("'L'"), std::string::npos);
  EXPECT_NE(errorOf([] { robotFromJson(nlohmann::json::parse(R"({"Lx": 1})")); }).find("unknown field 'Lx'"),
            std::string::npos);
  EXPECT_NE(errorOf([] { robotFromJson(nlohmann::json::parse(R"({"ellipse": {"a": "x"}})")); }).find("ellipse.a"),
            std::string::npos);
  EXPECT_NE(errorOf([] { Roadmap::openNewest("/nonexistent/store"); }).find("/nonexistent/store"), std::string::npos);
  std::string empty = scratchDir("empty");
  Catalog(empty, true);
  EXPECT_NE(errorOf([&] { Roadmap::openNewest(empty); }).find("no complete roadmap"), std::string::npos);
}

// A builder that died but is not yet reaped (a zombie: its batch was killed and init has not waited for it) is
// gone: its row becomes 'abandoned'. A builder still running (this process) keeps its row.
TEST(Store, ABuildWhoseBuilderIsAnUnreapedZombieIsAbandoned) {
  const std::string store = scratchDir("zombie-builder");
  RoadmapRecord rec;
  rec.robot_name = "default";
  rec.created_at = "2026-01-01T00:00:00.000Z";
  rec.fingerprint = "0000000000000000";
  rec.id = "20260101T000000000-dead";
  rec.directory = rec.id;
  Catalog(store, true);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // registers its build and dies at once, unreaped until the waitpid below
    try {
      Catalog(store, true).beginBuild(rec);
    } catch (...) {
      _exit(1);
    }
    _exit(0);
  }
  for (int i = 0; i < 500; ++i) {  // until the child is a zombie: its row is written by then
    std::ifstream stat("/proc/" + std::to_string(child) + "/stat");
    std::string line;
    std::getline(stat, line);
    if (line.size() > line.rfind(')') + 2 && line[line.rfind(')') + 2] == 'Z') break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  RoadmapRecord live = rec;
  live.id = "20260101T000000001-live";
  live.directory = live.id;
  Catalog catalog(store, true);
  catalog.beginBuild(live);
  EXPECT_EQ(catalog.abandonStaleBuilds(), 1);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(catalog.find(rec.id)->status, "abandoned");
  EXPECT_EQ(catalog.find(live.id)->status, "building");
}
