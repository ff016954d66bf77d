// The certified motion check on arms of 2 and 4 sections of their own geometry: its speed bound against finite
// differences of the reference chain's points, and its verdict against dense sampling of the reference chain's
// arcs and joints (sphere distances computed here).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "reference_chain.h"
#include "roadmap/motion/motion_check.h"
#include "section_references.h"
#include "test_arms.h"

using namespace roadmap;
namespace ref = roadmap::testing::reference;
using roadmap::testing::lengthsAlongSections;
using roadmap::testing::referenceLengths;
using roadmap::testing::TestArm;

namespace {

// A valid (l1, l2) of section i: inside its ellipse and its sampled range; sometimes nearly straight.
SectionLengths randomSection(std::mt19937_64& rng, const TestArm& arm, int i) {
  const SectionSampling& d = arm.disc.sections[i];
  std::uniform_real_distribution<double> u(d.length_min, d.length_max), tiny(-1e-6, 1e-6);
  if (rng() % 6 == 0) return {tiny(rng), tiny(rng)};
  for (;;) {
    const SectionLengths s{u(rng), u(rng)};
    if (arm.robot.sections[i].ellipse(s[0], s[1]) >= 0) return s;
  }
}

ArmLengths randomConfig(std::mt19937_64& rng, const TestArm& arm) {
  ArmLengths q(arm.robot.sectionCount());
  for (int i = 0; i < q.size(); ++i) q[i] = randomSection(rng, arm, i);
  return q;
}

// A second configuration near q (each length moved by up to `reach`), kept valid; sometimes a section swings
// through the straight configuration (l -> -l; the ellipse and the range are symmetric).
ArmLengths nearby(std::mt19937_64& rng, const ArmLengths& q, double reach, const TestArm& arm) {
  std::uniform_real_distribution<double> u(-reach, reach);
  ArmLengths out = q;
  for (int i = 0; i < q.size(); ++i) {
    if (rng() % 8 == 0) {
      out[i] = {-q[i][0], -q[i][1]};
      continue;
    }
    const SectionSampling& d = arm.disc.sections[i];
    for (int tries = 0; tries < 100; ++tries) {
      const SectionLengths s{std::clamp(q[i][0] + u(rng), d.length_min, d.length_max),
                             std::clamp(q[i][1] + u(rng), d.length_min, d.length_max)};
      if (arm.robot.sections[i].ellipse(s[0], s[1]) >= 0) {
        out[i] = s;
        break;
      }
    }
  }
  return out;
}

// Points of every part by the reference chain: arc i at xi = k / n as part 2 i, its joint segment at k / n as 2 i + 1.
std::vector<std::vector<ref::Vec3>> partPoints(const ArmLengths& q, const RobotDescription& robot, int n) {
  const ref::Lengths l = referenceLengths(q);
  const ref::Chain c = ref::chain(l, robot);
  std::vector<std::vector<ref::Vec3>> parts(2 * q.size());
  for (int i = 0; i < q.size(); ++i) {
    const ref::Vec3 p = c.end[i].block<3, 1>(0, 3), z = c.end[i].block<3, 1>(0, 2);
    const ref::BackbonePoints arc(c, l, robot, i);
    for (int k = 0; k <= n; ++k) {
      const long double x = static_cast<long double>(k) / n;
      parts[2 * i].push_back(arc(x));
      parts[2 * i + 1].push_back(p + z * (x * robot.sections[i].sigma));
    }
  }
  return parts;
}

struct Ball {
  ref::Vec3 centre;
  double radius;
};

// The smallest sphere distance minus arm_radius over `configs` + 1 configurations of the motion and `points` + 1
// points of each part: never below the true clearance.
double denseClearance(const ArmLengths& a, const ArmLengths& b, const RobotDescription& robot,
                      const std::vector<Ball>& balls, double arm_radius, int configs, int points) {
  double best = INFINITY;
  for (int k = 0; k <= configs; ++k)
    for (const auto& part : partPoints(lengthsAlongSections(a, b, k, configs), robot, points))
      for (const ref::Vec3& p : part)
        for (const Ball& s : balls) best = std::min(best, static_cast<double>((p - s.centre).norm()) - s.radius);
  return best - arm_radius;
}

double fastestPart(const MotionSpeedBound& bound) {
  double speed = 0;
  for (int s = 0; s < kMaxSections; ++s) speed = std::max({speed, bound.arc[s], bound.joint[s]});
  return speed;
}

class SectionsMotionCheck : public ::testing::TestWithParam<int> {
 protected:
  TestArm arm() const { return roadmap::testing::testArm(GetParam(), 6); }
};

}  // namespace

TEST_P(SectionsMotionCheck, SpeedBoundBoundsFiniteDifferencesOfTheReferenceChain) {
  const TestArm a = arm();
  const int n = a.robot.sectionCount();
  std::mt19937_64 rng(11 + n);
  double tightest = 0;  // largest observed speed / bound: the bound must not be vacuous either
  for (int trial = 0; trial < 150; ++trial) {
    const ArmLengths from = randomConfig(rng, a);
    const ArmLengths to = trial % 2 ? randomConfig(rng, a) : nearby(rng, from, 0.004, a);
    const MotionSpeedBound bound = motionSpeedBound(from, to, a.robot);
    for (int s = n; s < kMaxSections; ++s) {
      EXPECT_EQ(bound.arc[s], 0.0);
      EXPECT_EQ(bound.joint[s], 0.0);
    }
    const int steps = 48;
    auto prev = partPoints(from, a.robot, 12);
    for (int k = 1; k <= steps; ++k) {
      auto cur = partPoints(lengthsAlongSections(from, to, k, steps), a.robot, 12);
      for (int part = 0; part < 2 * n; ++part) {
        const double limit = part % 2 ? bound.joint[part / 2] : bound.arc[part / 2];
        for (size_t p = 0; p < cur[part].size(); ++p) {
          const double moved = static_cast<double>((cur[part][p] - prev[part][p]).norm());
          ASSERT_LE(moved, limit / steps * (1 + 1e-9) + 1e-13)
              << "trial " << trial << " part " << part << " point " << p << " step " << k;
          if (limit > 0) tightest = std::max(tightest, moved / (limit / steps));
        }
      }
      prev = std::move(cur);
    }
  }
  std::printf("%d sections: largest observed speed / bound %.3f\n", n, tightest);
  EXPECT_GT(tightest, 0.5);
}

TEST_P(SectionsMotionCheck, NeverClearWhenDenseSamplingFindsACollision) {
  const TestArm a = arm();
  const int n = a.robot.sectionCount();
  std::mt19937_64 rng(5 + n);
  std::uniform_real_distribution<double> unit(0, 1), centred(-1, 1);
  int passed = 0, rejected = 0, passed_near = 0, found = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const ArmLengths from = randomConfig(rng, a);
    const ArmLengths to = nearby(rng, from, trial % 3 == 0 ? 0.02 : 0.005, a);
    const double arm_radius = trial % 2 ? 0.004 : 0.0;
    // A sphere near a point of some part of the arm somewhere along the motion, touching it or not.
    const auto parts =
        partPoints(lengthsAlongSections(from, to, static_cast<int>(1000 * unit(rng)), 1000), a.robot, 20);
    int part = static_cast<int>(rng() % (2 * n));
    if (a.robot.sections[part / 2].sigma == 0) part &= ~1;
    const ref::Vec3 p = parts[part][rng() % parts[part].size()];
    const ref::Vec3 dir = ref::Vec3(centred(rng), centred(rng), centred(rng)).normalized();
    std::vector<Ball> balls;
    const double radius = 0.004 + 0.02 * unit(rng);
    balls.push_back({p + dir * static_cast<long double>(radius + arm_radius + 0.014 * unit(rng) - 0.002), radius});
    if (trial % 4 == 0)
      balls.push_back({ref::Vec3(0.1 * centred(rng), 0.1 * centred(rng), 0.1 + 0.2 * unit(rng)), 0.01});
    ObstacleList obstacles;
    for (const Ball& b : balls) obstacles.push_back(std::make_shared<Sphere>(b.centre.cast<double>(), b.radius));
    // Configurations dense enough that the arm moves at most 1.5 mm between two (the speed bound, checked above).
    const double speed = fastestPart(motionSpeedBound(from, to, a.robot));
    const int configs = std::clamp(static_cast<int>(std::ceil(speed / 0.0015)), 50, 2000);
    const double dense = denseClearance(from, to, a.robot, balls, arm_radius, configs, 16);
    const MotionClearance c = checkMotion(from, to, a.robot, obstacles, arm_radius);
    const MotionClearance verdict = certifyMotion(from, to, a.robot, obstacles, arm_radius);
    SCOPED_TRACE("trial " + std::to_string(trial));
    EXPECT_EQ(verdict.clear, c.clear);
    if (dense < 0) {
      ++found;
      ASSERT_FALSE(c.clear) << "passed a motion that collides under dense sampling, by " << -dense << " m";
      ASSERT_FALSE(verdict.clear) << "certified a motion that collides under dense sampling";
    }
    if (c.clear) {
      ++passed;
      passed_near += dense < 0.002;
      EXPECT_LE(c.min_clearance, dense + 1e-9);
      EXPECT_LE(verdict.min_clearance, dense + 1e-9);
    } else {
      ++rejected;
      EXPECT_LE(c.min_clearance, 0.0);
      // Not refused far from any obstacle: exact arc distances, sampled as finely, come within the sampling gap.
      const int fine = std::clamp(static_cast<int>(std::ceil(speed / 0.0002)), 200, 20000);
      const double exact = roadmap::testing::sampledMotionClearance(from, to, a.robot, obstacles, arm_radius, fine);
      EXPECT_LT(exact, 0.5 * speed / fine + 1e-6) << "refused a motion clear by a margin";
    }
  }
  std::printf("%d sections: passed %d (%d within 2 mm), rejected %d (%d found colliding by sampling)\n", n, passed,
              passed_near, rejected, found);
  EXPECT_GT(found, 40);
  EXPECT_GT(passed, 40);
  EXPECT_GT(passed_near, 10);
}

INSTANTIATE_TEST_SUITE_P(Arms, SectionsMotionCheck, ::testing::Values(2, 4),
                         [](const ::testing::TestParamInfo<int>& p) { return std::to_string(p.param) + "Sections"; });
