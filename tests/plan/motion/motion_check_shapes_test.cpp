// The certified motion check (docs/spec.md 10.1) for every obstacle kind against dense sampling: the motion's
// actuator interpolation and each part (arcs, joint segments) sampled densely, distances computed here
// with plain geometry (no distance code of the library).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "arm_setup.h"
#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/motion/motion_check.h"

using namespace roadmap;

namespace {

constexpr double kLmax = 0.0392;

// A shape with its independent distance (signed, metres) and its library obstacle.
struct Shape {
  std::function<double(const Eigen::Vector3d&)> distance;
  std::shared_ptr<const Obstacle> obstacle;
};

Shape sphereShape(const Eigen::Vector3d& c, double R) {
  return {[=](const Eigen::Vector3d& p) { return (p - c).norm() - R; }, std::make_shared<Sphere>(c, R)};
}

Shape boxShape(const Eigen::Vector3d& c, const Eigen::Vector3d& half, const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  auto d = [=](const Eigen::Vector3d& p) {
    Eigen::Vector3d local = R.transpose() * (p - c);
    Eigen::Vector3d outside = (local.cwiseAbs() - half).cwiseMax(0.0);
    if (outside.squaredNorm() > 0) return outside.norm();
    return -(half - local.cwiseAbs()).minCoeff();
  };
  return {d, std::make_shared<Box>(c, half, q)};
}

double toSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  Eigen::Vector3d ab = b - a;
  double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

Shape capsuleShape(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  return {[=](const Eigen::Vector3d& p) { return toSegment(p, a, b) - r; }, std::make_shared<Capsule>(a, b, r)};
}

Shape cloudShape(const std::vector<Eigen::Vector3d>& pts, double r) {
  auto d = [=](const Eigen::Vector3d& p) {
    double best = INFINITY;
    for (const Eigen::Vector3d& q : pts) best = std::min(best, (q - p).squaredNorm());
    return std::sqrt(best) - r;
  };
  return {d, std::make_shared<PointCloud>(pts, r)};
}

struct Motion {
  ArmLengths a = ArmLengths(3), b = ArmLengths(3);
};

SectionLengths randomSection(std::mt19937_64& rng, const RobotDescription& robot) {
  std::uniform_real_distribution<double> u(-kLmax, kLmax);
  for (;;) {
    SectionLengths s{u(rng), u(rng)};
    if (robot.sections[0].ellipse(s[0], s[1]) >= 0) return s;
  }
}

// Random configurations; the second one either anywhere or within `reach` of the first per length.
Motion randomMotion(std::mt19937_64& rng, const RobotDescription& robot, double reach) {
  Motion m;
  std::uniform_real_distribution<double> u(-reach, reach);
  for (int j = 0; j < 3; ++j) {
    m.a[j] = randomSection(rng, robot);
    m.b[j] = randomSection(rng, robot);
    if (reach <= 0) continue;
    for (int tries = 0; tries < 100; ++tries) {
      SectionLengths s{std::clamp(m.a[j][0] + u(rng), -kLmax, kLmax), std::clamp(m.a[j][1] + u(rng), -kLmax, kLmax)};
      if (robot.sections[0].ellipse(s[0], s[1]) >= 0) {
        m.b[j] = s;
        break;
      }
      m.b[j] = m.a[j];
    }
  }
  return m;
}

// Arm points at one configuration: each arc at xi = k / n and each joint segment at t = k / n.
void armPoints(const ArmLengths& q, const RobotDescription& robot, int n, std::vector<Eigen::Vector3d>& out) {
  out.clear();
  ArmPose pose = forwardKinematics(q, robot);
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k <= n; ++k) {
      double x = static_cast<double>(k) / n;
      out.push_back(applyFrame(pose.section_base[j], sectionPoint(pose.arcs[j], robot.sections[0].L, x)));
      if (robot.sections[0].sigma > 0)
        out.push_back(pose.section_end[j].p + x * robot.sections[0].sigma * pose.section_end[j].R.col(2));
    }
}

struct Sampling {
  int motion = 1000;  // configurations along the motion
  int part = 100;     // intervals per arc and joint segment
};

// Smallest sampled distance minus arm_radius, and how far below it the true minimum may lie: half the
// motion step times the speed bound plus half the spacing of the points along a part (distances are
// 1-Lipschitz in space).
struct Sampled {
  double clearance = INFINITY, gap = 0;
};
Sampled sampleMotion(const Motion& m, const RobotDescription& robot, const std::vector<Shape>& shapes,
                     double arm_radius, const Sampling& s) {
  Sampled out;
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k <= s.motion; ++k) {
    armPoints(interpolateLengths(m.a, m.b, static_cast<double>(k) / s.motion), robot, s.part, pts);
    for (const Shape& sh : shapes)
      for (const Eigen::Vector3d& p : pts) out.clearance = std::min(out.clearance, sh.distance(p) - arm_radius);
  }
  MotionSpeedBound bound = motionSpeedBound(m.a, m.b, robot);
  double speed = std::max(*std::max_element(bound.arc.begin(), bound.arc.end()),
                          *std::max_element(bound.joint.begin(), bound.joint.end()));
  out.gap = 0.5 * speed / s.motion + 0.5 * std::max(robot.sections[0].L, robot.sections[0].sigma) / s.part;
  return out;
}

// A point of the arm somewhere on the motion.
Eigen::Vector3d pointOnMotion(std::mt19937_64& rng, const Motion& m, const RobotDescription& robot) {
  std::vector<Eigen::Vector3d> pts;
  armPoints(interpolateLengths(m.a, m.b, std::uniform_real_distribution<double>(0, 1)(rng)), robot, 20, pts);
  return pts[rng() % pts.size()];
}

std::vector<RobotDescription> robots() {
  RobotDescription plain, jointed;
  eachSection(jointed, [](SectionGeometry& s) { s.sigma = 0.02; });
  eachSection(jointed, [](SectionGeometry& s) { s.gamma = 0.4; });
  return {plain, jointed};
}

struct Tally {
  int passed = 0, rejected = 0, colliding = 0, close = 0;
};

// One motion and its shapes: the check's verdict and clearance against the sampled ones.
void compare(const Motion& m, const RobotDescription& robot, const std::vector<Shape>& shapes, double arm_radius,
             const Sampling& s, Tally& t, const std::string& what) {
  ObstacleList obstacles;
  for (const Shape& sh : shapes) obstacles.push_back(sh.obstacle);
  Sampled dense = sampleMotion(m, robot, shapes, arm_radius, s);
  MotionClearance c = checkMotion(m.a, m.b, robot, obstacles, arm_radius);
  SCOPED_TRACE(what + ": sampled " + std::to_string(dense.clearance) + " gap " + std::to_string(dense.gap) +
               " reported " + std::to_string(c.min_clearance));
  if (dense.clearance < 0) ++t.colliding;
  if (std::abs(dense.clearance) < 0.002) ++t.close;
  if (c.clear) {
    ++t.passed;
    ASSERT_GT(dense.clearance, 0.0) << "passed a motion that collides under sampling";
    EXPECT_LE(c.min_clearance, dense.clearance + 1e-12) << "the clearance is not a lower bound";
    EXPECT_GE(c.min_clearance, dense.clearance - dense.gap - kClearanceTolerance - kArcDistanceTolerance);
  } else {
    ++t.rejected;
    EXPECT_LE(c.min_clearance, 0.0);
    EXPECT_LT(dense.clearance, dense.gap + kClearanceTolerance) << "rejected a motion clear by a margin";
  }
  EXPECT_EQ(certifyMotion(m.a, m.b, robot, obstacles, arm_radius).clear, c.clear);
}

// Moves a shape made by `make(offset)` so that its independent distance to p is about `target`.
Shape placeNear(const std::function<Shape(const Eigen::Vector3d&)>& make, const Eigen::Vector3d& p,
                const Eigen::Vector3d& dir, double target) {
  Eigen::Vector3d shift = 0.05 * dir;
  Shape sh = make(shift);
  for (int k = 0; k < 6; ++k) {
    shift -= dir * (sh.distance(p) - target);
    sh = make(shift);
  }
  return sh;
}

Eigen::Vector3d unitVector(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

// Random motions (nearby and far apart) with one shape of the kind placed at a random distance in
// [-3, 30] mm from a random arm point along the motion, sometimes with a second shape elsewhere.
void runKind(const std::function<Shape(std::mt19937_64&, const Eigen::Vector3d&)>& kind, int trials, const Sampling& s,
             uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  Tally t;
  for (const RobotDescription& robot : robots())
    for (int trial = 0; trial < trials; ++trial) {
      Motion m = randomMotion(rng, robot, trial % 4 == 0 ? 0.0 : trial % 2 ? 0.004 : 0.015);
      double arm_radius = trial % 3 == 0 ? 0.0 : 0.004;
      Eigen::Vector3d p = pointOnMotion(rng, m, robot), dir = unitVector(rng);
      uint64_t shape_seed = rng();
      auto make = [&](const Eigen::Vector3d& shift) {
        std::mt19937_64 same(shape_seed);  // the same shape at every shift
        return kind(same, p + shift);
      };
      const double u = unit(rng);  // most targets close to the arm, some up to 3 cm away
      std::vector<Shape> shapes{placeNear(make, p, dir, arm_radius + 0.033 * u * u - 0.003)};
      if (trial % 5 == 0) {
        std::mt19937_64 other(rng());
        shapes.push_back(kind(other, Eigen::Vector3d(0.3 * unit(rng) - 0.15, 0.3 * unit(rng) - 0.15, 0.3 * unit(rng))));
      }
      compare(m, robot, shapes, arm_radius, s, t, "trial " + std::to_string(trial));
      if (::testing::Test::HasFatalFailure()) return;
    }
  std::printf("passed %d, rejected %d, colliding under sampling %d, within 2 mm %d\n", t.passed, t.rejected,
              t.colliding, t.close);
  // Both verdicts, real collisions and close calls occur, or the comparison means little.
  EXPECT_GT(t.passed, trials / 4);
  EXPECT_GT(t.rejected, trials / 4);
  EXPECT_GT(t.colliding, trials / 8);
  EXPECT_GT(t.close, trials / 8);
}

Eigen::Quaterniond randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
}

}  // namespace

TEST(MotionCheckShapes, Sphere) {
  runKind(
      [](std::mt19937_64& rng, const Eigen::Vector3d& c) {
        return sphereShape(c, std::uniform_real_distribution<double>(0.004, 0.03)(rng));
      },
      60, {}, 1);
}

TEST(MotionCheckShapes, RotatedBox) {
  runKind(
      [](std::mt19937_64& rng, const Eigen::Vector3d& c) {
        std::uniform_real_distribution<double> h(0.002, 0.03);
        Eigen::Vector3d half(h(rng), h(rng), h(rng));
        return boxShape(c, half, randomRotation(rng));
      },
      60, {}, 2);
}

TEST(MotionCheckShapes, Capsule) {
  runKind(
      [](std::mt19937_64& rng, const Eigen::Vector3d& c) {
        std::uniform_real_distribution<double> u(-0.03, 0.03), r(0.003, 0.02);
        Eigen::Vector3d half(u(rng), u(rng), u(rng));
        return capsuleShape(c - half, c + half, r(rng));
      },
      60, {}, 3);
}

TEST(MotionCheckShapes, DegenerateCapsule) {
  runKind(
      [](std::mt19937_64& rng, const Eigen::Vector3d& c) {
        return capsuleShape(c, c, std::uniform_real_distribution<double>(0.003, 0.02)(rng));
      },
      40, {}, 4);
}

TEST(MotionCheckShapes, PointCloud) {
  // A clump of points of small balls: some motions slip between them.
  runKind(
      [](std::mt19937_64& rng, const Eigen::Vector3d& c) {
        std::uniform_real_distribution<double> u(-0.02, 0.02);
        std::vector<Eigen::Vector3d> pts;
        for (int k = 0; k < 60; ++k) pts.push_back(c + Eigen::Vector3d(u(rng), u(rng), u(rng)));
        return cloudShape(pts, std::uniform_real_distribution<double>(0.0005, 0.004)(rng));
      },
      40, {400, 50}, 5);
}

TEST(MotionCheckShapes, PointOnTheArmIsNeverPassed) {
  std::mt19937_64 rng(6);
  for (const RobotDescription& robot : robots())
    for (int trial = 0; trial < 40; ++trial) {
      Motion m = randomMotion(rng, robot, trial % 2 ? 0.0 : 0.01);
      Eigen::Vector3d p = pointOnMotion(rng, m, robot);
      // The arm passes through the point itself; a tiny ball and no arm radius still touch it.
      ObstacleList cloud{
          std::make_shared<PointCloud>(std::vector<Eigen::Vector3d>{p + Eigen::Vector3d(0.3, 0, 0), p}, 1e-6)};
      MotionClearance c = checkMotion(m.a, m.b, robot, cloud, 0.0);
      EXPECT_FALSE(c.clear) << "trial " << trial;
      EXPECT_LE(c.min_clearance, 0.0);
      EXPECT_FALSE(certifyMotion(m.a, m.b, robot, cloud, 0.0).clear);
      EXPECT_FALSE(checkPath({m.a, m.b}, robot, cloud, 0.0).clear);
    }
}

TEST(MotionCheckShapes, EmptyPointListIsNowhere) {
  std::mt19937_64 rng(7);
  RobotDescription robot = robots()[1];
  auto empty = std::make_shared<PointCloud>(std::vector<Eigen::Vector3d>{}, 0.01);
  for (int trial = 0; trial < 20; ++trial) {
    Motion m = randomMotion(rng, robot, 0.01);
    MotionClearance alone = checkMotion(m.a, m.b, robot, {empty}, 0.004);
    EXPECT_TRUE(alone.clear);
    EXPECT_EQ(alone.min_clearance, INFINITY);
    // Beside a sphere near the arm it changes nothing.
    Eigen::Vector3d p = pointOnMotion(rng, m, robot);
    auto sphere = std::make_shared<Sphere>(p + Eigen::Vector3d(0, 0, 0.02), 0.012 + 0.004 * (trial % 3));
    MotionClearance with = checkMotion(m.a, m.b, robot, {sphere, empty}, 0.004);
    MotionClearance without = checkMotion(m.a, m.b, robot, {sphere}, 0.004);
    EXPECT_EQ(with.clear, without.clear);
    EXPECT_EQ(with.min_clearance, without.min_clearance);
  }
}
