// The certified motion check against dense sampling of the motion (exact arc distances at 2001
// configurations), and its speed bound against finite differences of backbone points.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "arm_setup.h"
#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/motion/motion_check.h"

using namespace roadmap;

namespace {

constexpr double kLmax = 0.0392;

// A valid (l1, l2): inside the default ellipse and the actuator range; sometimes nearly straight.
SectionLengths randomSection(std::mt19937_64& rng, const RobotDescription& robot) {
  std::uniform_real_distribution<double> u(-kLmax, kLmax), tiny(-1e-6, 1e-6);
  if (rng() % 6 == 0) return {tiny(rng), tiny(rng)};
  for (;;) {
    SectionLengths s{u(rng), u(rng)};
    if (robot.sections[0].ellipse(s[0], s[1]) >= 0) return s;
  }
}

ArmLengths randomConfig(std::mt19937_64& rng, const RobotDescription& robot) {
  ArmLengths q(robot.sectionCount());
  for (auto& s : q) s = randomSection(rng, robot);
  return q;
}

// A second configuration near q (each length moved by up to `reach`), kept valid; sometimes a section
// swings through the straight configuration (l -> -l).
ArmLengths nearby(std::mt19937_64& rng, const ArmLengths& q, double reach, const RobotDescription& robot) {
  std::uniform_real_distribution<double> u(-reach, reach);
  ArmLengths out = q;
  for (int j = 0; j < 3; ++j) {
    if (rng() % 8 == 0) {
      out[j] = {-q[j][0], -q[j][1]};
      continue;
    }
    for (int tries = 0; tries < 100; ++tries) {
      SectionLengths s{std::clamp(q[j][0] + u(rng), -kLmax, kLmax), std::clamp(q[j][1] + u(rng), -kLmax, kLmax)};
      if (robot.sections[0].ellipse(s[0], s[1]) >= 0) {
        out[j] = s;
        break;
      }
    }
  }
  return out;
}

// World points of every part at a configuration: arc j at xi = k / n, joint segment j at t = k / n.
std::vector<std::vector<Eigen::Vector3d>> partPoints(const ArmLengths& q, const RobotDescription& robot, int n) {
  ArmPose pose = forwardKinematics(q, robot);
  std::vector<std::vector<Eigen::Vector3d>> parts(2 * 3);
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k <= n; ++k) {
      double x = static_cast<double>(k) / n;
      parts[2 * j].push_back(applyFrame(pose.section_base[j], sectionPoint(pose.arcs[j], robot.sections[0].L, x)));
      const Frame& end = pose.section_end[j];
      parts[2 * j + 1].push_back(end.p + x * robot.sections[0].sigma * end.R.col(2));
    }
  return parts;
}

// Smallest exact distance minus arm_radius over configurations s = k / samples.
double sampledClearance(const ArmLengths& a, const ArmLengths& b, const RobotDescription& robot,
                        const ObstacleList& obstacles, double arm_radius, int samples) {
  double best = INFINITY;
  for (int k = 0; k <= samples; ++k) {
    ArmPose pose = forwardKinematics(interpolateLengths(a, b, static_cast<double>(k) / samples), robot);
    for (const auto& ob : obstacles)
      for (int j = 0; j < 3; ++j) {
        best = std::min(best, ob->distanceToArc(pose.section_base[j], pose.arcs[j], robot.sections[0].L) - arm_radius);
        if (robot.sections[0].sigma > 0) {
          const Frame& e = pose.section_end[j];
          best = std::min(best, ob->distanceToSegment(e.p, e.p + robot.sections[0].sigma * e.R.col(2)) - arm_radius);
        }
      }
  }
  return best;
}

std::vector<RobotDescription> robots() {
  RobotDescription plain, jointed;
  eachSection(jointed, [](SectionGeometry& s) { s.sigma = 0.02; });
  eachSection(jointed, [](SectionGeometry& s) { s.gamma = 0.4; });
  return {plain, jointed};
}

// A point of one of the arcs somewhere along the motion a -> b and a random unit direction: where a test puts a
// sphere that the motion may touch.
std::pair<Eigen::Vector3d, Eigen::Vector3d> arcPointOnTheMotion(std::mt19937_64& rng, const ArmLengths& a,
                                                                const ArmLengths& b, const RobotDescription& robot) {
  std::uniform_real_distribution<double> unit(0, 1), centred(-1, 1);
  auto parts = partPoints(interpolateLengths(a, b, unit(rng)), robot, 20);
  Eigen::Vector3d p = parts[2 * (rng() % 3)][rng() % parts[0].size()];
  Eigen::Vector3d dir(centred(rng), centred(rng), centred(rng));
  return {p, dir.normalized()};
}

}  // namespace

TEST(MotionSpeedBound, BoundsFiniteDifferencesOfBackbonePoints) {
  std::mt19937_64 rng(11);
  double tightest = 0;  // largest observed speed / bound: the bound must not be vacuous either
  for (const RobotDescription& robot : robots()) {
    for (int trial = 0; trial < 300; ++trial) {
      ArmLengths a = randomConfig(rng, robot);
      ArmLengths b = trial % 2 ? randomConfig(rng, robot) : nearby(rng, a, 0.004, robot);
      MotionSpeedBound bound = motionSpeedBound(a, b, robot);
      const int steps = 64;
      const double h = 1.0 / steps;
      auto prev = partPoints(a, robot, 24);
      for (int k = 1; k <= steps; ++k) {
        auto cur = partPoints(interpolateLengths(a, b, k * h), robot, 24);
        for (int part = 0; part < 2 * 3; ++part) {
          double limit = part % 2 ? bound.joint[part / 2] : bound.arc[part / 2];
          for (size_t p = 0; p < cur[part].size(); ++p) {
            double moved = (cur[part][p] - prev[part][p]).norm();
            ASSERT_LE(moved, limit * h * (1 + 1e-9) + 1e-15)
                << "trial " << trial << " part " << part << " point " << p << " step " << k;
            if (limit > 0) tightest = std::max(tightest, moved / (limit * h));
          }
        }
        prev = std::move(cur);
      }
    }
  }
  std::printf("largest observed speed / bound: %.3f\n", tightest);
  EXPECT_GT(tightest, 0.5);
}

TEST(MotionSpeedBound, StraightThroughZeroIsFinite) {
  // Section 1 swings from bending towards +x to bending towards -x through the straight configuration:
  // theta jumps by pi there, the bending vector (and so the bound) does not.
  RobotDescription robot;
  ArmLengths a{{0.02, 0.01}, {0, 0}, {0, 0}}, b{{-0.02, -0.01}, {0, 0}, {0, 0}};
  MotionSpeedBound bound = motionSpeedBound(a, b, robot);
  double w = 2.0 / (std::sqrt(3.0) * robot.sections[0].r) * std::sqrt(0.04 * 0.04 - 0.04 * 0.02 + 0.02 * 0.02);
  EXPECT_NEAR(bound.arc[0], 0.5 * robot.sections[0].L * w, 1e-9);
  EXPECT_NEAR(bound.arc[2], 2.5 * robot.sections[0].L * w, 1e-9);
}

TEST(MotionCheck, NeverPassesWhatDenseSamplingFindsColliding) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0, 1), gauss_free(-1, 1);
  int passed = 0, rejected = 0, passed_near = 0;
  uint64_t evaluations = 0, certify_evaluations = 0;
  for (const RobotDescription& robot : robots()) {
    for (int trial = 0; trial < 400; ++trial) {
      ArmLengths a = randomConfig(rng, robot);
      ArmLengths b = nearby(rng, a, trial % 3 == 0 ? 0.02 : 0.005, robot);
      double arm_radius = trial % 2 ? 0.004 : 0.0;
      // A sphere near a point of the arm somewhere along the motion, touching it or not.
      auto parts = partPoints(interpolateLengths(a, b, unit(rng)), robot, 20);
      int part = robot.sections[0].sigma > 0 ? static_cast<int>(rng() % (2 * 3)) : 2 * static_cast<int>(rng() % 3);
      Eigen::Vector3d p = parts[part][rng() % parts[part].size()];
      Eigen::Vector3d dir(gauss_free(rng), gauss_free(rng), gauss_free(rng));
      double radius = 0.004 + 0.02 * unit(rng);
      Eigen::Vector3d centre = p + dir.normalized() * (radius + arm_radius + 0.014 * unit(rng) - 0.002);
      ObstacleList obstacles{std::make_shared<Sphere>(centre, radius)};
      if (trial % 4 == 0)  // a second obstacle elsewhere
        obstacles.push_back(std::make_shared<Sphere>(
            Eigen::Vector3d(0.1 * gauss_free(rng), 0.1 * gauss_free(rng), 0.1 + 0.2 * unit(rng)), 0.01));
      const int samples = 2000;
      double dense = sampledClearance(a, b, robot, obstacles, arm_radius, samples);
      MotionClearance c = checkMotion(a, b, robot, obstacles, arm_radius);
      MotionSpeedBound bound = motionSpeedBound(a, b, robot);
      double speed = std::max(*std::max_element(bound.arc.begin(), bound.arc.end()),
                              *std::max_element(bound.joint.begin(), bound.joint.end()));
      double sampling_gap = 0.5 * speed / samples;  // the true minimum is at least dense - sampling_gap
      EXPECT_GT(c.evaluations, 0u);
      if (c.clear) {
        ++passed;
        ASSERT_GT(dense, 0.0) << "trial " << trial << ": passed a motion that collides under sampling";
        EXPECT_LE(c.min_clearance, dense + 1e-12) << "trial " << trial;
        EXPECT_GE(c.min_clearance, dense - sampling_gap - kClearanceTolerance - 1e-9) << "trial " << trial;
        if (dense < 0.002) ++passed_near;
        evaluations += c.evaluations;
      } else {
        ++rejected;
        EXPECT_LE(c.min_clearance, 0.0);
        EXPECT_LT(dense, sampling_gap + 1e-6) << "trial " << trial << ": rejected a motion clear by a margin";
      }
      MotionClearance verdict = certifyMotion(a, b, robot, obstacles, arm_radius);
      EXPECT_EQ(verdict.clear, c.clear) << "trial " << trial;
      certify_evaluations += verdict.evaluations;
      if (verdict.clear) {
        EXPECT_LE(verdict.min_clearance, dense + 1e-12);
      }
    }
  }
  std::printf("passed %d (%d within 2 mm), rejected %d, %.1f evaluations per passed motion, %.1f per verdict only\n",
              passed, passed_near, rejected, static_cast<double>(evaluations) / passed,
              static_cast<double>(certify_evaluations) / (passed + rejected));
  // Both outcomes occur often, and close calls are among the passes.
  EXPECT_GT(passed, 150);
  EXPECT_GT(rejected, 150);
  EXPECT_GT(passed_near, 30);
}

TEST(MotionCheck, GivenEndClearancesGiveTheSameVerdict) {
  // The search keeps each configuration's part distances across the motions that share it: the verdict and
  // the bound must be those of certifyMotion, with the ends' evaluations saved.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0, 1);
  int clear = 0, blocked = 0;
  for (const RobotDescription& robot : robots()) {
    for (int trial = 0; trial < 300; ++trial) {
      ArmLengths a = randomConfig(rng, robot), b = nearby(rng, a, trial % 2 ? 0.02 : 0.005, robot);
      const double arm_radius = trial % 3 ? 0.0 : 0.003;
      const auto [p, dir] = arcPointOnTheMotion(rng, a, b, robot);
      const double radius = 0.005 + 0.1 * unit(rng);
      ObstacleList obstacles{std::make_shared<Sphere>(p + dir * (radius + 0.01 * unit(rng)), radius)};
      if (trial % 4 == 0) obstacles.push_back(std::make_shared<Sphere>(Eigen::Vector3d(0.05, -0.05, 0.2), 0.02));
      const PartClearances at_a = partClearances(a, robot, obstacles, arm_radius),
                           at_b = partClearances(b, robot, obstacles, arm_radius);
      for (int k = 0; k < 2 * 3; ++k)
        if (robot.sections[0].sigma == 0 && k % 2) {
          EXPECT_EQ(at_a[k], INFINITY);
        }
      MotionClearance plain = certifyMotion(a, b, robot, obstacles, arm_radius);
      MotionClearance given = certifyMotion(a, b, robot, obstacles, arm_radius, at_a, at_b);
      EXPECT_EQ(given.clear, plain.clear) << "trial " << trial;
      EXPECT_EQ(given.min_clearance, plain.min_clearance) << "trial " << trial;
      const uint64_t ends = 2 * obstacles.size() * (robot.sections[0].sigma > 0 ? 2 * 3 : 3);
      if (given.clear || given.evaluations > 0) {
        EXPECT_EQ(given.evaluations + ends, plain.evaluations);
      }
      clear += plain.clear;
      blocked += !plain.clear;
    }
  }
  EXPECT_GT(clear, 50);
  EXPECT_GT(blocked, 100);
}

TEST(MotionCheck, EndsClearByMoreThanTheSweepCertifyWithoutSampling) {
  // The cheap certificate: when, for every part, the two ends' distances exceed the part's speed bound (how
  // far any of its points can move over the motion) plus twice the arm radius, the motion is clear with no
  // configuration sampled in between; dense sampling must agree. When it does not hold for some part, the
  // check samples (or finds a collision) and its verdict still agrees with dense sampling.
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> unit(0, 1);
  int at_once = 0, sampled = 0, collided_at_first_sample = 0;
  for (const RobotDescription& robot : robots()) {
    for (int trial = 0; trial < 300; ++trial) {
      ArmLengths a = randomConfig(rng, robot), b = nearby(rng, a, trial % 2 ? 0.01 : 0.002, robot);
      const double arm_radius = trial % 3 ? 0.0 : 0.002;
      const auto [p, dir] = arcPointOnTheMotion(rng, a, b, robot);
      const double radius = 0.01 + 0.1 * unit(rng);
      const double gap = 0.03 * unit(rng) - 0.005;  // sometimes inside: the sphere swallows the arm midway
      ObstacleList obstacles{std::make_shared<Sphere>(p + dir * (radius + gap), radius)};
      const PartClearances at_a = partClearances(a, robot, obstacles, arm_radius),
                           at_b = partClearances(b, robot, obstacles, arm_radius);
      if (std::min(*std::min_element(at_a.begin(), at_a.end()), *std::min_element(at_b.begin(), at_b.end())) <
          arm_radius)
        continue;  // an end collides: not a motion between free configurations
      const MotionSpeedBound speed = motionSpeedBound(a, b, robot);
      bool ends_suffice = true;
      for (int j = 0; j < 3; ++j) {
        ends_suffice &= at_a[2 * j] + at_b[2 * j] - speed.arc[j] > 2 * arm_radius + 1e-7;
        if (robot.sections[0].sigma > 0)
          ends_suffice &= at_a[2 * j + 1] + at_b[2 * j + 1] - speed.joint[j] > 2 * arm_radius + 1e-7;
      }
      const MotionClearance c = certifyMotion(a, b, robot, obstacles, arm_radius, at_a, at_b);
      const double dense = sampledClearance(a, b, robot, obstacles, arm_radius, 2000);
      SCOPED_TRACE("trial " + std::to_string(trial));
      if (ends_suffice) {
        ++at_once;
        EXPECT_TRUE(c.clear);
        EXPECT_EQ(c.evaluations, 0u);  // no configuration between the ends evaluated
        EXPECT_GT(dense, 0.0);
        EXPECT_LE(c.min_clearance, dense + 1e-12);
      } else {
        ++sampled;
        EXPECT_GT(c.evaluations, 0u);
        if (c.clear) {
          EXPECT_GT(dense, 0.0);
        }
        if (!c.clear && c.evaluations == obstacles.size() * (robot.sections[0].sigma > 0 ? 2 * 3 : 3))
          ++collided_at_first_sample;  // the midpoint was inside: refused at once
      }
    }
  }
  std::printf("%d certified from the ends alone, %d sampled (%d refused at the first sample)\n", at_once, sampled,
              collided_at_first_sample);
  EXPECT_GT(at_once, 10);
  EXPECT_GT(sampled, 50);
  EXPECT_GT(collided_at_first_sample, 10);
}

TEST(MotionCheck, RejectsAMotionThatCollidesOnlyBetweenItsEnds) {
  // Section 1 swings from +x to -x through straight; midway the arm stands straight up, the ends are bent.
  RobotDescription robot;
  ArmLengths a{{0.03, 0.0}, {0, 0}, {0, 0}}, b{{-0.03, 0.0}, {0, 0}, {0, 0}};
  Eigen::Vector3d tip_mid = forwardKinematics(interpolateLengths(a, b, 0.5), robot).tip;
  EXPECT_NEAR(tip_mid.z(), 3 * robot.sections[0].L, 1e-12);
  ObstacleList obstacles{std::make_shared<Sphere>(tip_mid + Eigen::Vector3d(0, 0, 0.004), 0.005)};
  ASSERT_FALSE(inCollision(forwardKinematics(a, robot), robot, obstacles, 0.0));
  ASSERT_FALSE(inCollision(forwardKinematics(b, robot), robot, obstacles, 0.0));
  MotionClearance c = checkMotion(a, b, robot, obstacles, 0.0);
  EXPECT_FALSE(c.clear);
  EXPECT_LE(c.min_clearance, 0.0);
  EXPECT_FALSE(checkPath({a, b}, robot, obstacles, 0.0).clear);
  // Raised by 2 mm it is clear by 1 mm: passed, and the clearance is reported within tolerance.
  ObstacleList above{std::make_shared<Sphere>(tip_mid + Eigen::Vector3d(0, 0, 0.006), 0.005)};
  MotionClearance ok = checkMotion(a, b, robot, above, 0.0);
  EXPECT_TRUE(ok.clear);
  EXPECT_LE(ok.min_clearance, 0.001 + 1e-9);  // a lower bound, within the tolerance
  EXPECT_GE(ok.min_clearance, 0.001 - kClearanceTolerance);
  // A finer tolerance asked of a path gives a finer figure.
  const MotionClearance sharp = checkPath({a, b}, robot, above, 0.0, Deadline(), 1e-6);
  EXPECT_TRUE(sharp.clear);
  EXPECT_NEAR(sharp.min_clearance, 0.001 - 0.5e-6, 0.5e-6 + 1e-9);
  // The same ball as a point cloud of one point, whose distances are searched lower bounds: as fine.
  ObstacleList above_cloud{
      std::make_shared<PointCloud>(std::vector<Eigen::Vector3d>{tip_mid + Eigen::Vector3d(0, 0, 0.006)}, 0.005)};
  const MotionClearance sharp_cloud = checkPath({a, b}, robot, above_cloud, 0.0, Deadline(), 1e-6);
  EXPECT_TRUE(sharp_cloud.clear);
  EXPECT_NEAR(sharp_cloud.min_clearance, 0.001 - 0.5e-6, 0.5e-6 + 1e-9);
  // The arm radius counts: 1.5 mm of radius makes it touch.
  EXPECT_FALSE(checkMotion(a, b, robot, above, 0.0015).clear);
  EXPECT_TRUE(checkMotion(a, b, robot, above, 0.0005).clear);
}

TEST(MotionCheck, FarObstaclesCostOneCertificate) {
  RobotDescription robot;
  std::mt19937_64 rng(3);
  ArmLengths a = randomConfig(rng, robot), b = nearby(rng, a, 0.003, robot);
  ObstacleList far{std::make_shared<Sphere>(Eigen::Vector3d(2, 2, 2), 0.1)};
  MotionClearance c = certifyMotion(a, b, robot, far, 0.0);
  EXPECT_TRUE(c.clear);
  EXPECT_EQ(c.evaluations, 2u * 3);  // the two ends only
  EXPECT_TRUE(checkMotion(a, b, robot, {}, 0.0).clear);
  EXPECT_EQ(checkMotion(a, b, robot, {}, 0.0).min_clearance, INFINITY);
}

TEST(MotionCheck, PathIsTheWorstOfItsMotions) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> unit(0, 1);
  RobotDescription robot = robots()[1];
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<ArmLengths> path{randomConfig(rng, robot)};
    for (int k = 0; k < 5; ++k) path.push_back(nearby(rng, path.back(), 0.006, robot));
    Eigen::Vector3d p = forwardKinematics(path[2], robot).tip;
    ObstacleList obstacles{std::make_shared<Sphere>(p + Eigen::Vector3d(0.01 * unit(rng), 0.012, 0), 0.006)};
    MotionClearance whole = checkPath(path, robot, obstacles, 0.001);
    bool all = true;
    double worst = INFINITY;
    for (size_t i = 0; i + 1 < path.size(); ++i) {
      MotionClearance m = checkMotion(path[i], path[i + 1], robot, obstacles, 0.001);
      all = all && m.clear;
      worst = std::min(worst, m.min_clearance);
    }
    EXPECT_EQ(whole.clear, all) << "trial " << trial;
    if (all) {
      EXPECT_NEAR(whole.min_clearance, worst, kClearanceTolerance) << "trial " << trial;
    }
  }
}
