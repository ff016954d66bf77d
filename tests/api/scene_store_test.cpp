// Scenes (docs/spec.md 12.2): the store's versions, budget and least-recently-used order, and plans that
// name a scene answered as the same plans with the scene's obstacles inline.
#include <gtest/gtest.h>

#include "roadmap/api/engine.h"
#include "roadmap/api/scene_store.h"
#include "roadmap/collision/obstacle_shapes.h"
#include "small_roadmap.h"

namespace roadmap {
namespace {

using nlohmann::json;

Scene sceneOf(const std::string& name, size_t cloud_points, const std::string& space = "default",
              const std::string& client = "") {
  Scene s;
  s.space = space;
  s.client = client;
  s.name = name;
  std::vector<Eigen::Vector3d> pts;
  for (size_t i = 0; i < cloud_points; ++i) pts.emplace_back(0.01 * i, 0.2, 0.1);
  if (cloud_points) s.obstacles.push_back(std::make_shared<PointCloud>(pts, 0.01));
  s.obstacles.push_back(std::make_shared<Sphere>(Eigen::Vector3d(0, 0, 0.3), 0.05));
  s.bytes = obstacleBytes(s.obstacles);
  return s;
}

TEST(SceneStore, VersionsGrowAndReplacingKeepsOneCopy) {
  SceneStore store(SceneLimits{});
  auto a1 = store.put(sceneOf("a", 10));
  auto b = store.put(sceneOf("b", 0));
  auto a2 = store.put(sceneOf("a", 20));
  EXPECT_LT(a1->version, b->version);
  EXPECT_LT(b->version, a2->version);
  EXPECT_EQ(store.get("default", "", "a"), a2);
  EXPECT_EQ(store.list("default", "").size(), 2u);
  EXPECT_EQ(store.bytes(), a2->bytes + b->bytes);
  EXPECT_EQ(a1->obstacles.size(), 2u);  // a replaced scene stays whole for whoever still holds it
  EXPECT_TRUE(store.remove("default", "", "a"));
  EXPECT_FALSE(store.remove("default", "", "a"));
  EXPECT_EQ(store.get("default", "", "a"), nullptr);
  EXPECT_EQ(store.bytes(), b->bytes);
}

TEST(SceneStore, EachSpaceHasItsOwnScenesWithinOneBudget) {
  SceneStore store(SceneLimits{});
  auto mine = store.put(sceneOf("cell", 10, "arm-a"));
  auto theirs = store.put(sceneOf("cell", 30, "arm-b"));
  EXPECT_EQ(store.get("arm-a", "", "cell"), mine);
  EXPECT_EQ(store.get("arm-b", "", "cell"), theirs);
  EXPECT_EQ(store.get("default", "", "cell"), nullptr);
  EXPECT_EQ(store.list("arm-a", "").size(), 1u);
  EXPECT_EQ(store.bytes(), mine->bytes + theirs->bytes);
  EXPECT_TRUE(store.remove("arm-b", "", "cell"));
  EXPECT_EQ(store.get("arm-a", "", "cell"), mine);
}

TEST(SceneStore, BudgetDropsTheLeastRecentlyUsed) {
  const size_t one = obstacleBytes(sceneOf("x", 100).obstacles);
  SceneLimits limits;
  limits.budget_bytes = 2 * one + one / 2;  // two scenes fit, three do not
  SceneStore store(limits);
  store.put(sceneOf("a", 100));
  auto held = store.put(sceneOf("b", 100));
  ASSERT_NE(store.get("default", "", "a"), nullptr);  // a is now more recent than b
  store.put(sceneOf("c", 100));
  EXPECT_EQ(store.get("default", "", "b"), nullptr);
  EXPECT_NE(store.get("default", "", "a"), nullptr);
  EXPECT_NE(store.get("default", "", "c"), nullptr);
  EXPECT_EQ(store.dropped(), 1u);
  EXPECT_LE(store.bytes(), limits.budget_bytes);
  EXPECT_EQ(held->name, "b");  // dropped, still whole for its holder
  limits.max_scenes = 1;
  SceneStore one_scene(limits);
  one_scene.put(sceneOf("a", 0));
  one_scene.put(sceneOf("b", 0));
  EXPECT_EQ(one_scene.list("default", "").size(), 1u);
  EXPECT_EQ(one_scene.list("default", "")[0]->name, "b");
}

TEST(SceneStore, ClientsSeeOnlyTheirOwnScenesOfAName) {
  SceneStore store(SceneLimits{});
  store.divideAmong({"arm-a", "arm-b"});
  auto mine = store.put(sceneOf("cell", 10, "default", "arm-a"));
  EXPECT_EQ(store.get("default", "arm-b", "cell"), nullptr);
  EXPECT_TRUE(store.list("default", "arm-b").empty());
  EXPECT_EQ(store.remove("default", "arm-b", "cell"), nullptr);
  bool replaced = true;
  auto theirs = store.put(sceneOf("cell", 0, "default", "arm-b"), &replaced);
  EXPECT_FALSE(replaced);  // a scene of the same name, but another client's: a new one
  EXPECT_EQ(store.get("default", "arm-a", "cell"), mine);
  EXPECT_EQ(store.get("default", "arm-b", "cell"), theirs);
  EXPECT_EQ(store.bytes("arm-a"), mine->bytes);
  EXPECT_EQ(store.bytes(), mine->bytes + theirs->bytes);
  EXPECT_EQ(store.put(sceneOf("cell", 0, "default", "stranger")), nullptr);  // no share, nothing stored
  EXPECT_EQ(store.list("default", "stranger").size(), 0u);
}

TEST(SceneStore, AClientsUploadsDropOnlyItsOwnOlderScenes) {
  const size_t one = obstacleBytes(sceneOf("x", 100).obstacles);
  SceneLimits limits;
  limits.budget_bytes = 2 * (2 * one + one / 2);  // per client: two scenes fit, three do not
  limits.max_scenes = 6;                          // per client: 3
  SceneStore store(limits);
  store.divideAmong({"arm-a", "arm-b"});
  EXPECT_EQ(store.share("arm-a").bytes, 2 * one + one / 2);
  EXPECT_EQ(store.share("arm-a").scenes, 3u);
  EXPECT_EQ(store.share("nobody").bytes, 0u);
  store.put(sceneOf("a1", 100, "default", "arm-a"));
  store.put(sceneOf("a2", 100, "default", "arm-a"));
  for (int i = 0; i < 5; ++i) store.put(sceneOf("b" + std::to_string(i), 100, "default", "arm-b"));
  EXPECT_NE(store.get("default", "arm-a", "a1"), nullptr);
  EXPECT_NE(store.get("default", "arm-a", "a2"), nullptr);
  EXPECT_EQ(store.list("default", "arm-b").size(), 2u);
  EXPECT_EQ(store.dropped("arm-b"), 3u);
  EXPECT_EQ(store.dropped("arm-a"), 0u);
  EXPECT_LE(store.bytes("arm-b"), store.share("arm-b").bytes);
  // The count share: four small scenes of one client keep three, the other client's stay.
  for (int i = 0; i < 4; ++i) store.put(sceneOf("s" + std::to_string(i), 0, "default", "arm-b"));
  EXPECT_EQ(store.list("default", "arm-b").size(), 3u);
  EXPECT_EQ(store.list("default", "arm-a").size(), 2u);
  // a1 is older than a2, but was used last: a2 goes.
  ASSERT_NE(store.get("default", "arm-a", "a1"), nullptr);
  store.put(sceneOf("a3", 100, "default", "arm-a"));
  EXPECT_EQ(store.get("default", "arm-a", "a2"), nullptr);
  EXPECT_NE(store.get("default", "arm-a", "a1"), nullptr);
}

TEST(SceneStore, ADividedBudgetDropsTheScenesOfClientsWithoutAShare) {
  SceneStore store(SceneLimits{});
  store.divideAmong({"arm-a", "arm-b"});
  auto a = store.put(sceneOf("cell", 10, "default", "arm-a"));
  auto b = store.put(sceneOf("cell", 10, "default", "arm-b"));
  store.divideAmong({"arm-a", "arm-c"});
  EXPECT_EQ(store.get("default", "arm-a", "cell"), a);
  EXPECT_EQ(store.get("default", "arm-b", "cell"), nullptr);
  EXPECT_EQ(store.bytes(), a->bytes);
  EXPECT_EQ(store.share("arm-c").bytes, SceneLimits{}.budget_bytes / 2);
  EXPECT_EQ(b->name, "cell");  // still whole for whoever holds it
}

TEST(SceneStore, Names) {
  for (const char* ok : {"a", "0", "cell-3_table", "abcdefghijklmnopqrstuvwxyz0123456789-_abcdefghijklmnopqrstuvwxyz0"})
    EXPECT_EQ(validSceneName(ok), std::string(ok).size() <= 64) << ok;
  for (const char* bad : {"", "-a", "_a", "A", "a b", "a/b", "a.b", "..", "caf\xc3\xa9"})
    EXPECT_FALSE(validSceneName(bad)) << bad;
}

// Timing fields differ run to run; everything else must not.
json withoutTimes(json j) {
  if (j.is_object()) {
    json out = json::object();
    for (auto& [k, v] : j.items())
      if (k.size() < 3 || k.compare(k.size() - 3, 3, "_ms") != 0) out[k] = withoutTimes(v);
    return out;
  }
  if (j.is_array())
    for (auto& v : j) v = withoutTimes(v);
  return j;
}

class SceneEngineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { roadmap_ = testing::smallRoadmap(6, 0.01).rm; }
  static void TearDownTestSuite() { roadmap_.reset(); }

  template <class F>
  static ErrorCode codeOf(F&& f) {
    try {
      f();
    } catch (const RequestError& e) {
      return e.code;
    }
    ADD_FAILURE() << "no RequestError";
    return ErrorCode::Internal;
  }

  // Obstacles near the arm's reach, so that they change answers: a sphere and a cloud.
  static json sceneObstacles() {
    json cloud = json::array();
    for (int i = 0; i < 40; ++i)
      cloud.push_back({0.05 * std::cos(i * 0.3), 0.15 + 0.002 * i, 0.2 + 0.05 * std::sin(i * 0.3)});
    return json::array({{{"type", "sphere"}, {"center", {0.12, -0.05, 0.25}}, {"radius", 0.06}},
                        {{"type", "points"}, {"points", cloud}, {"radius", 0.01}}});
  }
  static json ownObstacles() {
    return json::array({{{"type", "box"}, {"center", {-0.1, 0.1, 0.2}}, {"half_extents", {0.03, 0.03, 0.03}}}});
  }

  static std::shared_ptr<const Roadmap> roadmap_;
};
std::shared_ptr<const Roadmap> SceneEngineTest::roadmap_;

TEST_F(SceneEngineTest, APlanNamingASceneAnswersAsItsObstaclesInline) {
  auto scenes = std::make_shared<SceneStore>(SceneLimits{});
  Engine engine(roadmap_, nullptr, {}, scenes);
  json put = engine.putScene("cell", {{"obstacles", sceneObstacles()}});
  EXPECT_EQ(put["obstacles"], 2);
  EXPECT_EQ(put["points"], 40);
  EXPECT_FALSE(put["replaced"].get<bool>());
  const Roadmap& rm = *roadmap_;
  int compared = 0, differs_without = 0;
  for (uint32_t k = 0; k < 12; ++k) {
    const uint32_t start = (k * 7919u) % static_cast<uint32_t>(rm.configurationCount()),
                   goal = (k * 104729u + 17u) % static_cast<uint32_t>(rm.configurationCount());
    for (const char* refine : {"auto", "none"}) {
      json base = {{"start", {{"id", start}}}, {"goal", {{"id", goal}}}, {"options", {{"refine", refine}}}};
      json inline_all = base, named = base, named_plus = base, bare = base;
      inline_all["obstacles"] = sceneObstacles();
      for (auto& o : ownObstacles()) inline_all["obstacles"].push_back(o);
      named["scene"] = "cell";
      named_plus["scene"] = "cell";
      named_plus["obstacles"] = ownObstacles();
      json a = engine.plan(inline_all), b = engine.plan(named_plus);
      ASSERT_EQ(b["scene"]["name"], "cell");
      EXPECT_EQ(b["scene"]["version"], put["version"]);
      b.erase("scene");
      EXPECT_EQ(withoutTimes(a), withoutTimes(b)) << start << " -> " << goal << " " << refine;
      json only_scene = base;
      only_scene["obstacles"] = sceneObstacles();
      json c = engine.plan(named);
      c.erase("scene");
      EXPECT_EQ(withoutTimes(engine.plan(only_scene)), withoutTimes(c));
      differs_without += withoutTimes(engine.plan(bare)) != withoutTimes(c);
      ++compared;
    }
  }
  EXPECT_EQ(compared, 24);
  EXPECT_GT(differs_without, 0) << "the scene's obstacles changed no answer: the test would not see them ignored";
  json ik = {{"start", {{"id", 5}}},
             {"goal", {{"id", 900 % static_cast<uint32_t>(rm.configurationCount())}}},
             {"scene", "cell"}};
  json ik_inline = ik;
  ik_inline.erase("scene");
  ik_inline["obstacles"] = sceneObstacles();
  json named_ik = engine.ik(ik);
  EXPECT_EQ(named_ik["scene"]["name"], "cell");
  named_ik.erase("scene");
  EXPECT_EQ(withoutTimes(named_ik), withoutTimes(engine.ik(ik_inline)));
}

TEST_F(SceneEngineTest, ErrorsNameWhatIsWrong) {
  SceneLimits limits;
  limits.max_points = 30;
  auto scenes = std::make_shared<SceneStore>(limits);
  Engine engine(roadmap_, nullptr, {}, scenes);
  const json plan = {{"start", {{"id", 0}}}, {"goal", {{"id", 1}}}, {"scene", "missing"}};
  EXPECT_EQ(codeOf([&] { engine.plan(plan); }), ErrorCode::SceneNotFound);
  AlwaysAdmitted slots;
  json batch = engine.planBatch({{"queries", {plan}}}, slots).body;  // each query's error is its own result
  EXPECT_EQ(batch["results"][0]["error"]["code"], "scene_not_found") << batch.dump();
  for (const json& bad_name : {json("A"), json(3), json("a/b")}) {
    json p = plan;
    p["scene"] = bad_name;
    EXPECT_EQ(codeOf([&] { engine.plan(p); }), ErrorCode::InvalidField) << bad_name;
  }
  EXPECT_EQ(codeOf([&] { engine.putScene("Bad", {{"obstacles", json::array()}}); }), ErrorCode::InvalidSceneName);
  EXPECT_EQ(codeOf([&] { engine.putScene("ok", {{"obstacles", sceneObstacles()}}); }), ErrorCode::SceneTooLarge);
  EXPECT_EQ(codeOf([&] { engine.putScene("ok", json::object()); }), ErrorCode::MissingField);
  EXPECT_EQ(codeOf([&] { engine.putScene("ok", {{"obstacles", 1}}); }), ErrorCode::InvalidField);
  EXPECT_EQ(codeOf([&] {
              engine.putScene("ok", {{"obstacles", json::array()}, {"extra", 1}});
            }),
            ErrorCode::UnknownField);
  EXPECT_EQ(codeOf([&] { engine.getScene("ok"); }), ErrorCode::SceneNotFound);
  EXPECT_EQ(codeOf([&] { engine.deleteScene("ok"); }), ErrorCode::SceneNotFound);
  EXPECT_EQ(engine.listScenes()["scenes"].size(), 0u);  // refused uploads leave nothing behind
  limits.max_points = 1000;
  limits.budget_bytes = 1000;  // less than one 40-point cloud
  Engine tight(roadmap_, nullptr, {}, std::make_shared<SceneStore>(limits));
  EXPECT_EQ(codeOf([&] { tight.putScene("ok", {{"obstacles", sceneObstacles()}}); }), ErrorCode::SceneTooLarge);
  Engine none(roadmap_, nullptr, {});
  EXPECT_EQ(codeOf([&] { none.plan(plan); }), ErrorCode::SceneNotFound);
}

TEST_F(SceneEngineTest, ListGetDelete) {
  Engine engine(roadmap_, nullptr, {}, std::make_shared<SceneStore>(SceneLimits{}));
  json a = engine.putScene("a", {{"obstacles", sceneObstacles()}});
  json b = engine.putScene("b", {{"obstacles", ownObstacles()}});
  json a2 = engine.putScene("a", {{"obstacles", sceneObstacles()}});
  EXPECT_TRUE(a2["replaced"].get<bool>());
  EXPECT_EQ(a2["digest"], a["digest"]);  // same obstacles, same digest
  EXPECT_NE(b["digest"], a["digest"]);
  EXPECT_GT(a2["version"].get<uint64_t>(), a["version"].get<uint64_t>());
  json list = engine.listScenes();
  ASSERT_EQ(list["scenes"].size(), 2u);
  EXPECT_EQ(list["scenes"][0]["name"], "a");
  EXPECT_EQ(list["bytes"], a2["bytes"].get<size_t>() + b["bytes"].get<size_t>());
  EXPECT_EQ(engine.getScene("b")["version"], b["version"]);
  EXPECT_EQ(engine.deleteScene("b")["deleted"]["version"], b["version"]);
  EXPECT_EQ(engine.listScenes()["scenes"].size(), 1u);
}

TEST_F(SceneEngineTest, APlanNamingASceneSeesTheCallersOwnScene) {
  auto scenes = std::make_shared<SceneStore>(SceneLimits{});
  scenes->divideAmong({"arm-a", "arm-b"});
  Engine engine(roadmap_, nullptr, {}, scenes);
  auto as = [](const char* client) {
    RequestBounds b;
    b.client = client;
    return b;
  };
  json a = engine.putScene("cell", {{"obstacles", sceneObstacles()}}, as("arm-a"));
  json b = engine.putScene("cell", {{"obstacles", json::array()}}, as("arm-b"));
  EXPECT_FALSE(b["replaced"].get<bool>());
  EXPECT_NE(a["digest"], b["digest"]);
  const json plan = {{"start", {{"id", 0}}}, {"goal", {{"id", 1}}}, {"scene", "cell"}};
  EXPECT_EQ(engine.plan(plan, as("arm-a"))["scene"]["digest"], a["digest"]);
  EXPECT_EQ(engine.plan(plan, as("arm-b"))["scene"]["digest"], b["digest"]);
  AlwaysAdmitted slots;
  EXPECT_EQ(engine.planBatch({{"queries", {plan}}}, slots, as("arm-a")).body["results"][0]["scene"]["digest"],
            a["digest"]);
  EXPECT_EQ(codeOf([&] { engine.plan(plan, as("arm-c")); }), ErrorCode::SceneNotFound);
  EXPECT_EQ(engine.listScenes(as("arm-b"))["scenes"].size(), 1u);
  EXPECT_EQ(engine.listScenes(as("arm-b"))["budget_bytes"], SceneLimits{}.budget_bytes / 2);
  EXPECT_EQ(engine.deleteScene("cell", as("arm-b"))["deleted"]["digest"], b["digest"]);
  EXPECT_EQ(engine.getScene("cell", as("arm-a"))["digest"], a["digest"]);
  EXPECT_EQ(codeOf([&] {
              engine.putScene("cell", {{"obstacles", json::array()}}, as("arm-c"));
            }),
            ErrorCode::Forbidden);
}

}  // namespace
}  // namespace roadmap
