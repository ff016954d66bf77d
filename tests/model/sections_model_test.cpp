// Arms of 1 to 5 sections, each with its own geometry and sampling: forward kinematics against the elementary
// chain of docs/spec.md 1, ids against mixed-radix numbers counted here, and robot descriptions in both forms.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <regex>
#include <string>

#include "reference_chain.h"
#include "roadmap/model/discretization.h"
#include "roadmap/model/kinematics.h"
#include "roadmap/model/robot_json.h"

using namespace roadmap;
namespace ref = roadmap::testing::reference;
using nlohmann::json;

namespace {

struct Rng {
  std::mt19937_64 gen;
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(gen); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(gen); }
};

// A section unlike the default in every field; the valid ellipse scaled with r as the default one's.
SectionGeometry randomSection(Rng& rng) {
  SectionGeometry s;
  s.L = rng.uniform(0.05, 0.3);
  s.r = rng.uniform(0.006, 0.02);
  s.sigma = rng.integer(0, 3) == 0 ? 0.0 : rng.uniform(0.0, 0.03);
  s.gamma = rng.integer(0, 3) == 0 ? 0.0 : rng.uniform(-M_PI, M_PI);
  const double k = s.r / 0.0125;
  s.ellipse.a *= rng.uniform(0.8, 1.2);
  s.ellipse.c *= rng.uniform(0.8, 1.2);
  s.ellipse.b *= rng.uniform(0.8, 1.2);
  s.ellipse.f *= k * k;
  return s;
}

SectionSampling randomSampling(Rng& rng, const SectionGeometry& s, int lo, int hi) {
  SectionSampling d;
  d.samples_per_actuator = rng.integer(lo, hi);
  d.length_min = -0.0392 * s.r / 0.0125 * rng.uniform(0.8, 1.1);
  d.length_max = 0.0392 * s.r / 0.0125 * rng.uniform(0.8, 1.1);
  return d;
}

RobotDescription randomRobot(Rng& rng, int n) {
  RobotDescription robot;
  robot.sections = PerSection<SectionGeometry>();
  for (int i = 0; i < n; ++i) robot.sections.push_back(randomSection(rng));
  return robot;
}

Discretization randomDiscretization(Rng& rng, const RobotDescription& robot, int lo, int hi) {
  Discretization disc;
  disc.sections = PerSection<SectionSampling>();
  for (const SectionGeometry& s : robot.sections) disc.sections.push_back(randomSampling(rng, s, lo, hi));
  disc.cube_size = rng.uniform(0.01, 0.1);
  return disc;
}

void expectFrame(const Frame& f, const ref::Mat4& m, const std::string& what) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(f.p[i], static_cast<double>(m(i, 3)), 1e-12) << what;
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(f.R(i, j), static_cast<double>(m(i, j)), 1e-12) << what;
  }
}

json objects(int n) {
  json list = json::array();
  for (int i = 0; i < n; ++i) list.push_back(json::object());
  return list;
}

std::string errorOf(const json& j) {
  try {
    namedRobotFromJson(j, NamedRobot{});
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SectionsKinematics, ForwardKinematicsOfOneToFiveSectionsEqualsTheElementaryChain) {
  Rng rng{std::mt19937_64(41)};
  for (int n = 1; n <= kMaxSections; ++n) {
    for (int trial = 0; trial < 300; ++trial) {
      const RobotDescription robot = randomRobot(rng, n);
      ArmLengths lengths(n);
      ref::Lengths l;
      for (int i = 0; i < n; ++i) {
        const bool straight = rng.integer(0, 7) == 0;
        lengths[i] = {straight ? 0.0 : rng.uniform(-0.04, 0.04), straight ? 0.0 : rng.uniform(-0.04, 0.04)};
        l.push_back(lengths[i]);
      }
      const ArmPose pose = forwardKinematics(lengths, robot);
      const ref::Chain c = ref::chain(l, robot);
      const std::string what = std::to_string(n) + " sections, trial " + std::to_string(trial);
      ASSERT_EQ(pose.arcs.size(), n);
      ASSERT_EQ(pose.section_base.size(), n);
      ASSERT_EQ(pose.section_end.size(), n);
      for (int i = 0; i < n; ++i) {
        const ref::Arc a = ref::arc(l[i][0], l[i][1], robot.sections[i].r);
        EXPECT_NEAR(pose.arcs[i].theta, static_cast<double>(a.theta), 1e-13) << what;
        EXPECT_NEAR(pose.arcs[i].phi, static_cast<double>(a.phi), 1e-13) << what;
        expectFrame(pose.section_base[i], c.base[i], what + " base of section " + std::to_string(i + 1));
        expectFrame(pose.section_end[i], c.end[i], what + " end of section " + std::to_string(i + 1));
      }
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(pose.tip[k], static_cast<double>(c.tip()[k]), 1e-12) << what;
    }
  }
}

TEST(SectionsKinematics, BackbonePointsFollowEachSectionsOwnLength) {
  Rng rng{std::mt19937_64(43)};
  for (int n = 1; n <= kMaxSections; ++n) {
    for (int trial = 0; trial < 50; ++trial) {
      const RobotDescription robot = randomRobot(rng, n);
      ArmLengths lengths(n);
      ref::Lengths l;
      for (int i = 0; i < n; ++i) {
        lengths[i] = {rng.uniform(-0.04, 0.04), rng.uniform(-0.04, 0.04)};
        l.push_back(lengths[i]);
      }
      const std::vector<Eigen::Vector3d> pts = backbonePoints(forwardKinematics(lengths, robot), robot, 10);
      ASSERT_EQ(pts.size(), 1u + 10u * n);
      EXPECT_EQ(pts[0], Eigen::Vector3d::Zero());
      const ref::Chain c = ref::chain(l, robot);
      for (int i = 0; i < n; ++i)
        for (int k = 1; k <= 10; ++k) {
          const ref::Vec3 p = ref::backbonePoint(c, l, robot, i, k / 10.0L);
          for (int d = 0; d < 3; ++d)
            EXPECT_NEAR(pts[1 + 10 * i + (k - 1)][d], static_cast<double>(p[d]), 1e-12)
                << n << " sections, section " << i + 1 << " point " << k;
        }
    }
  }
}

TEST(SectionsSampleSet, EachSectionHasItsOwnGridOfValidSamples) {
  Rng rng{std::mt19937_64(47)};
  for (int n = 1; n <= kMaxSections; ++n) {
    const RobotDescription robot = randomRobot(rng, n);
    const Discretization disc = randomDiscretization(rng, robot, 3, 12);
    const SampleSet set(robot, disc);
    const ref::Grid grid(robot, disc);
    ASSERT_EQ(set.sectionCount(), n);
    for (int i = 0; i < n; ++i) {
      const SectionSamples& s = set.section(i);
      ASSERT_EQ(s.size(), static_cast<int>(grid.sections[i].size())) << n << " sections, section " << i + 1;
      EXPECT_EQ(s.samplesPerActuator(), disc.sections[i].samples_per_actuator);
      for (int o = 0; o < s.size(); ++o) {
        const ref::GridSample& g = grid.sections[i][o];
        EXPECT_EQ(s[o].j1, g.j1);
        EXPECT_EQ(s[o].j2, g.j2);
        EXPECT_EQ(s.ordinalOf(g.j1, g.j2), o);
        EXPECT_NEAR(s[o].l1, g.l1, 1e-16);
        EXPECT_NEAR(s[o].l2, g.l2, 1e-16);
      }
    }
  }
}

TEST(SectionsSampleSet, IdsAreMixedRadixNumbersSectionOneMostSignificant) {
  Rng rng{std::mt19937_64(53)};
  for (int n = 1; n <= kMaxSections; ++n) {
    for (int arm = 0; arm < 3; ++arm) {
      const RobotDescription robot = randomRobot(rng, n);
      const Discretization disc = randomDiscretization(rng, robot, 3, n <= 2 ? 16 : 8);
      const SampleSet set(robot, disc);
      const ref::Grid grid(robot, disc);
      uint64_t product = 1;  // counted independently of both the grid and the product
      for (int i = 0; i < n; ++i) product *= ref::validSamples(robot.sections[i], disc.sections[i]).size();
      ASSERT_EQ(set.configurationCount(), product) << n << " sections";
      ASSERT_EQ(grid.count(), product);
      // Every id when there are few, else the ends and random ones.
      std::vector<uint64_t> ids;
      if (product <= 100000) {
        for (uint64_t id = 0; id < product; ++id) ids.push_back(id);
      } else {
        ids = {0, 1, product - 2, product - 1};
        for (int k = 0; k < 20000; ++k) ids.push_back(rng.gen() % product);
      }
      for (uint64_t id : ids) {
        const std::vector<int> d = grid.digits(id);
        ASSERT_EQ(grid.number(d), id);
        SectionOrdinals o;
        for (int i = 0; i < n; ++i) o.s[i] = d[i];
        ASSERT_EQ(set.encode(o), id) << n << " sections";
        const SectionOrdinals back = set.decode(static_cast<uint32_t>(id));
        for (int i = 0; i < n; ++i) ASSERT_EQ(back.s[i], d[i]) << n << " sections, id " << id << " section " << i + 1;
        const ArmLengths l = set.lengths(back);
        ASSERT_EQ(l.size(), n);
        for (int i = 0; i < n; ++i) {
          EXPECT_NEAR(l[i][0], grid.sections[i][d[i]].l1, 1e-16);
          EXPECT_NEAR(l[i][1], grid.sections[i][d[i]].l2, 1e-16);
        }
      }
      // The last id is every section's last sample.
      const SectionOrdinals last = set.decode(static_cast<uint32_t>(product - 1));
      for (int i = 0; i < n; ++i) EXPECT_EQ(last.s[i], static_cast<int>(grid.sections[i].size()) - 1);
    }
  }
}

TEST(SectionsSampleSet, TipIsForwardKinematicsOfTheLengthsBitForBit) {
  Rng rng{std::mt19937_64(59)};
  for (int n = 1; n <= kMaxSections; ++n) {
    const RobotDescription robot = randomRobot(rng, n);
    const Discretization disc = randomDiscretization(rng, robot, 4, 9);
    const SampleSet set(robot, disc);
    const ref::Grid grid(robot, disc);
    for (int k = 0; k < 5000; ++k) {
      const uint32_t id = static_cast<uint32_t>(rng.gen() % set.configurationCount());
      const SectionOrdinals o = set.decode(id);
      const ArmPose fk = forwardKinematics(set.lengths(o), robot);
      const Eigen::Vector3d tip = set.tip(o);
      ASSERT_EQ(tip.x(), fk.tip.x()) << n << " sections, id " << id;
      ASSERT_EQ(tip.y(), fk.tip.y()) << n << " sections, id " << id;
      ASSERT_EQ(tip.z(), fk.tip.z()) << n << " sections, id " << id;
      EXPECT_EQ(set.pose(o).tip, fk.tip);
      const ref::Vec3 expected = ref::chain(grid.lengths(id), robot).tip();
      for (int d = 0; d < 3; ++d) ASSERT_NEAR(tip[d], static_cast<double>(expected[d]), 1e-12);
    }
  }
}

TEST(SectionsDescription, BothFormsParse) {
  const json legacy = {{"L", 0.12}, {"r", 0.011}, {"sigma", 0.01}, {"gamma", 0.2}, {"ellipse", {{"f", 0.0006}}}};
  const RobotDescription a = robotFromJson(legacy);
  ASSERT_EQ(a.sectionCount(), 3);
  for (const SectionGeometry& s : a.sections) {
    EXPECT_EQ(s.L, 0.12);
    EXPECT_EQ(s.r, 0.011);
    EXPECT_EQ(s.sigma, 0.01);
    EXPECT_EQ(s.gamma, 0.2);
    EXPECT_EQ(s.ellipse.f, 0.0006);
    EXPECT_EQ(s.ellipse.a, -0.5766);  // left out: the default
  }
  // The same arm in the sectioned form.
  EXPECT_EQ(robotFromJson({{"sections", {legacy, legacy, legacy}}}).sections, a.sections);
  // Sections of their own; what a section leaves out is the default.
  const json sectioned = {
      {"sections", {{{"L", 0.2}}, {{"r", 0.009}, {"gamma", -1.0}}, {{"sigma", 0.02}}, json::object()}}};
  const RobotDescription b = robotFromJson(sectioned);
  ASSERT_EQ(b.sectionCount(), 4);
  const SectionGeometry d;
  EXPECT_EQ(b.sections[0].L, 0.2);
  EXPECT_EQ(b.sections[0].r, d.r);
  EXPECT_EQ(b.sections[1].r, 0.009);
  EXPECT_EQ(b.sections[1].gamma, -1.0);
  EXPECT_EQ(b.sections[1].L, d.L);
  EXPECT_EQ(b.sections[2].sigma, 0.02);
  EXPECT_EQ(b.sections[3], d);
  // A discretization per section, or one value for all.
  const NamedRobot named = namedRobotFromJson(
      {{"sections", {{{"L", 0.2}}, {{"L", 0.1}}}},
       {"discretization", {{"samples_per_actuator", {7, 5}}, {"length_max", 0.03}, {"cube_size", 0.02}}}},
      NamedRobot{});
  ASSERT_EQ(named.disc.sections.size(), 2);
  EXPECT_EQ(named.disc.sections[0].samples_per_actuator, 7);
  EXPECT_EQ(named.disc.sections[1].samples_per_actuator, 5);
  EXPECT_EQ(named.disc.sections[0].length_max, 0.03);
  EXPECT_EQ(named.disc.sections[1].length_max, 0.03);
  EXPECT_EQ(named.disc.sections[1].length_min, SectionSampling{}.length_min);
  EXPECT_EQ(named.disc.cube_size, 0.02);
}

TEST(SectionsDescription, CanonicalFormIsLegacyOnlyForThreeIdenticalSections) {
  Rng rng{std::mt19937_64(61)};
  const SectionGeometry s = randomSection(rng);
  NamedRobot three;
  three.robot.sections = PerSection<SectionGeometry>(3, s);
  const json legacy = namedRobotToJson(three);
  EXPECT_FALSE(legacy.contains("sections")) << legacy.dump();
  EXPECT_EQ(legacy["L"], s.L);
  EXPECT_EQ(legacy["gamma"], s.gamma);
  EXPECT_TRUE(legacy["discretization"]["samples_per_actuator"].is_number_integer());
  // Any other number of identical sections, or three of which one differs in one field: sectioned.
  for (int n : {1, 2, 4, 5}) {
    NamedRobot r;
    r.robot.sections = PerSection<SectionGeometry>(n, s);
    r.disc.sections = PerSection<SectionSampling>(n);
    const json j = namedRobotToJson(r);
    ASSERT_TRUE(j.contains("sections")) << j.dump();
    EXPECT_EQ(j["sections"].size(), static_cast<size_t>(n));
    EXPECT_FALSE(j.contains("L"));
  }
  for (int field = 0; field < 5; ++field) {
    NamedRobot r = three;
    SectionGeometry& g = r.robot.sections[field % 3];
    if (field == 0) g.L += 0.01;
    if (field == 1) g.r *= 1.1;
    if (field == 2) g.sigma += 0.001;
    if (field == 3) g.gamma += 0.1;
    if (field == 4) g.ellipse.b *= 1.01;
    const json j = namedRobotToJson(r);
    ASSERT_TRUE(j.contains("sections")) << "field " << field;
    EXPECT_EQ(j["sections"].size(), 3u);
    EXPECT_FALSE(j.contains("L"));
  }
  // Three identical sections sampled apart: the legacy form with the discretization an array of 3.
  NamedRobot sampled = three;
  sampled.disc.sections[2].samples_per_actuator = 9;
  const json j = namedRobotToJson(sampled);
  EXPECT_FALSE(j.contains("sections"));
  EXPECT_EQ(j["discretization"]["samples_per_actuator"], json({32, 32, 9}));
  EXPECT_TRUE(j["discretization"]["length_min"].is_number());
}

TEST(SectionsDescription, CanonicalFormRoundTrips) {
  Rng rng{std::mt19937_64(67)};
  for (int n = 1; n <= kMaxSections; ++n)
    for (int trial = 0; trial < 20; ++trial) {
      NamedRobot r;
      r.name = "arm-" + std::to_string(n) + "-" + std::to_string(trial);
      r.robot = randomRobot(rng, n);
      r.disc = randomDiscretization(rng, r.robot, 3, 6);
      if (trial % 4 == 0) r.disc.sections = PerSection<SectionSampling>(n, r.disc.sections[0]);  // scalars
      if (trial % 5 == 0 && n == 3) r.robot.sections = PerSection<SectionGeometry>(3, r.robot.sections[1]);
      const std::string text = namedRobotToJson(r).dump();
      const NamedRobot back = namedRobotFromJson(json::parse(text), NamedRobot{});
      EXPECT_EQ(back.name, r.name);
      EXPECT_EQ(back.robot.sections, r.robot.sections) << text;
      EXPECT_EQ(back.disc.sections, r.disc.sections) << text;
      EXPECT_EQ(back.disc.cube_size, r.disc.cube_size);
      EXPECT_EQ(namedRobotToJson(back).dump(), text);
      // A field is an array of n exactly when its sections differ.
      const json d = json::parse(text)["discretization"];
      bool alike[3] = {true, true, true};
      for (const SectionSampling& s : r.disc.sections) {
        alike[0] = alike[0] && s.samples_per_actuator == r.disc.sections[0].samples_per_actuator;
        alike[1] = alike[1] && s.length_min == r.disc.sections[0].length_min;
        alike[2] = alike[2] && s.length_max == r.disc.sections[0].length_max;
      }
      const char* fields[3] = {"samples_per_actuator", "length_min", "length_max"};
      for (int f = 0; f < 3; ++f) {
        EXPECT_EQ(d[fields[f]].is_array(), !alike[f]) << fields[f] << " " << text;
        if (!alike[f]) {
          EXPECT_EQ(d[fields[f]].size(), static_cast<size_t>(n));
        }
      }
    }
}

TEST(SectionsDescription, BadSectionListsAreRefusedNamingTheField) {
  const std::string empty = errorOf({{"sections", json::array()}});
  EXPECT_NE(empty.find("'sections'"), std::string::npos) << empty;
  const std::string six = errorOf({{"sections", objects(6)}});
  EXPECT_NE(six.find("'sections'"), std::string::npos) << six;
  EXPECT_NE(six.find("5"), std::string::npos) << six;
  EXPECT_EQ(errorOf({{"sections", objects(5)}, {"discretization", {{"samples_per_actuator", 6}}}}), "");
  EXPECT_NE(errorOf({{"sections", json::object()}}).find("'sections'"), std::string::npos);
  EXPECT_NE(errorOf({{"sections", {{{"L", -0.1}}}}}).find("sections[0].L"), std::string::npos);
  EXPECT_NE(errorOf({{"sections", {json::object(), {{"q", 1}}}}}).find("sections[1].q"), std::string::npos);
  // A discretization array of another length than the sections.
  for (const char* field : {"samples_per_actuator", "length_min", "length_max"}) {
    const json value = std::string(field) == "samples_per_actuator" ? json({5, 6, 7}) : json({-0.03, -0.02, -0.01});
    const json two = {{"sections", {json::object(), json::object()}}, {"discretization", {{field, value}}}};
    const std::string e = errorOf(two);
    EXPECT_NE(e.find(std::string("discretization.") + field), std::string::npos) << e;
    json legacy = {{"L", 0.1}, {"discretization", {{field, {value[0], value[1]}}}}};
    const std::string f = errorOf(legacy);
    EXPECT_NE(f.find(std::string("discretization.") + field), std::string::npos) << f;
  }
  // Top-level section fields beside "sections".
  for (const char* field : {"L", "r", "sigma", "gamma", "ellipse"}) {
    json j = {{"sections", {json::object()}}};
    j[field] = std::string(field) == "ellipse" ? json({{"f", 0.0007}}) : json(0.1);
    const std::string e = errorOf(j);
    EXPECT_NE(e.find(std::string("'") + field + "'"), std::string::npos) << e;
    EXPECT_NE(e.find("sections"), std::string::npos) << e;
  }
}

TEST(SectionsDescription, AnIdSpaceBeyond32BitsNamesACapThatFits) {
  // Every section's count of valid samples under a cap on samples per actuator, multiplied.
  auto configurations = [](const NamedRobot& r, int cap) {
    long double total = 1;
    for (int i = 0; i < r.robot.sectionCount(); ++i) {
      SectionSampling s = r.disc.sections[i];
      s.samples_per_actuator = std::min(s.samples_per_actuator, cap);
      total *= ref::validSamples(r.robot.sections[i], s).size();
    }
    return total;
  };
  const long double ids = 4294967296.0L;
  Rng rng{std::mt19937_64(71)};
  json alike = {{"sections", objects(5)}, {"discretization", {{"samples_per_actuator", 64}}}};
  json apart = {{"sections", json::array()},
                {"discretization", {{"samples_per_actuator", {64, 12, 40, 64, 9}}, {"cube_size", 0.05}}}};
  for (int i = 0; i < 5; ++i) {
    const SectionGeometry s = randomSection(rng);
    apart["sections"].push_back({{"L", s.L}, {"r", s.r}, {"ellipse", {{"f", s.ellipse.f}, {"b", s.ellipse.b}}}});
  }
  for (const json& j : {alike, apart}) {
    const std::string e = errorOf(j);
    ASSERT_NE(e.find("discretization.samples_per_actuator"), std::string::npos) << e;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(e, m, std::regex("at most ([0-9]+) samples per actuator"))) << e;
    const int cap = std::stoi(m[1]);
    // The description as it would be parsed without the id space: the same robot and samples.
    NamedRobot r;
    r.robot = robotFromJson({{"sections", j["sections"]}});
    r.disc = discretizationFromJson(j["discretization"], r.robot.sectionCount(), Discretization{});
    int most = 0;
    for (const SectionSampling& s : r.disc.sections) most = std::max(most, s.samples_per_actuator);
    ASSERT_GE(configurations(r, most), ids);
    EXPECT_LT(configurations(r, cap), ids) << "cap " << cap;
    // No larger cap fits (beyond the largest given, a cap changes nothing).
    for (int larger = cap + 1; larger <= most; ++larger) EXPECT_GE(configurations(r, larger), ids) << "cap " << larger;
    // Capped as the message says, the description is accepted and its ids fit.
    json capped = j;
    json& spa = capped["discretization"]["samples_per_actuator"];
    if (spa.is_array())
      for (json& v : spa) v = std::min(v.get<int>(), cap);
    else
      spa = cap;
    EXPECT_EQ(errorOf(capped), "");
    Discretization fits = r.disc;
    for (SectionSampling& s : fits.sections) s.samples_per_actuator = std::min(s.samples_per_actuator, cap);
    EXPECT_EQ(static_cast<long double>(SampleSet(r.robot, fits).configurationCount()), configurations(r, cap));
    Discretization beyond = r.disc;
    for (SectionSampling& s : beyond.sections) s.samples_per_actuator = std::min(s.samples_per_actuator, cap + 1);
    EXPECT_THROW(SampleSet(r.robot, beyond), std::invalid_argument);
  }
}
