// Box, capsule and point cloud distances against dense sampling and independent formulas.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <optional>
#include <random>

#include "arm_setup.h"
#include "roadmap/collision/obstacle_shapes.h"

using namespace roadmap;

namespace {

constexpr int kArcSamples = 20000;

// Independent signed distances (no code shared with the library's kinds).
double referenceBox(const Box& b, const Eigen::Vector3d& p) {
  Eigen::Vector3d q = b.rotation().transpose() * (p - b.center());
  Eigen::AlignedBox3d box(-b.halfExtents(), b.halfExtents());
  if (!box.contains(q)) return box.exteriorDistance(q);
  return -(b.halfExtents() - q.cwiseAbs()).minCoeff();
}
double referenceCapsule(const Capsule& c, const Eigen::Vector3d& p) {
  // Dense sampling of the axis plus the analytic clamp, whichever is smaller (both upper bounds).
  Eigen::Vector3d d = c.b() - c.a();
  double t = d.squaredNorm() > 0 ? (p - c.a()).dot(d) / d.squaredNorm() : 0.0;
  t = t < 0 ? 0 : t > 1 ? 1 : t;
  return (c.a() + t * d - p).norm() - c.radius();
}
double referenceCloud(const PointCloud& c, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& q : c.points()) best = std::min(best, (q - p).norm());
  return best - c.radius();
}
double reference(const Obstacle& o, const Eigen::Vector3d& p) {
  if (auto* b = dynamic_cast<const Box*>(&o)) return referenceBox(*b, p);
  if (auto* c = dynamic_cast<const Capsule*>(&o)) return referenceCapsule(*c, p);
  return referenceCloud(dynamic_cast<const PointCloud&>(o), p);
}

struct Arc {
  Frame base;
  ArcParams params;
};

// The smallest reference distance over n + 1 evenly spaced arc points; the true minimum lies
// within L / (2 n) below it (distances are 1-Lipschitz along the arc length).
double sampledArc(const Obstacle& o, const Arc& arc, double L, int n = kArcSamples) {
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= n; ++k)
    best = std::min(best, reference(o, applyFrame(arc.base, sectionPoint(arc.params, L, double(k) / n))));
  return best;
}

struct Scene {
  RobotDescription robot;
  std::mt19937_64 rng{12345};
  std::uniform_real_distribution<double> unit{0.0, 1.0};

  std::optional<Eigen::Vector3d> anchor;  // when set, obstacles are drawn around it

  double uniform(double a, double b) { return a + (b - a) * unit(rng); }
  Eigen::Vector3d point() {
    if (anchor) return *anchor + Eigen::Vector3d(uniform(-0.1, 0.1), uniform(-0.1, 0.1), uniform(-0.1, 0.1));
    return {uniform(-0.35, 0.35), uniform(-0.35, 0.35), uniform(-0.1, 0.4)};
  }
  Eigen::Quaterniond rotation() {
    Eigen::Vector4d v(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    return Eigen::Quaterniond(v[0], v[1], v[2], v[3]).normalized();
  }
  // A random section arc of the default robot (any of the three sections).
  Arc arc() {
    ArmLengths l(3);
    for (auto& s : l) {
      do {
        s = {uniform(-0.0392, 0.0392), uniform(-0.0392, 0.0392)};
      } while (robot.sections[0].ellipse(s[0], s[1]) < 0);
    }
    ArmPose pose = forwardKinematics(l, robot);
    int i = static_cast<int>(unit(rng) * 3) % 3;
    return {pose.section_base[i], pose.arcs[i]};
  }
  std::shared_ptr<Obstacle> box() {
    return std::make_shared<Box>(
        point(), Eigen::Vector3d(uniform(0.005, 0.12), uniform(0.005, 0.12), uniform(0.005, 0.12)), rotation());
  }
  std::shared_ptr<Obstacle> capsule(bool degenerate = false) {
    Eigen::Vector3d a = point();
    Eigen::Vector3d b = degenerate ? a : Eigen::Vector3d(a + 0.2 * (point() - point()));
    return std::make_shared<Capsule>(a, b, uniform(0.005, 0.08));
  }
  std::shared_ptr<Obstacle> cloud(int n = 300) {
    Eigen::Vector3d c = point();
    double r = uniform(0.02, 0.15);
    std::vector<Eigen::Vector3d> pts;
    for (int k = 0; k < n; ++k) {
      Eigen::Vector3d d(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      pts.push_back(c + r * d.normalized() * (unit(rng) < 0.3 ? unit(rng) : 1.0));
    }
    return std::make_shared<PointCloud>(pts, uniform(0.002, 0.02));
  }
};

// The kinds' arc distances: certified (never above the sampled minimum) and tight.
void checkArcs(Scene& s, const std::function<std::shared_ptr<Obstacle>()>& make, int trials, double tol) {
  int near = 0, overlap = 0;
  const double L = s.robot.sections[0].L, spacing = L / (2.0 * kArcSamples);
  for (int t = 0; t < trials; ++t) {
    Arc arc = s.arc();
    s.anchor = applyFrame(arc.base, sectionPoint(arc.params, L, s.unit(s.rng)));
    auto o = make();
    s.anchor.reset();
    double sampled = sampledArc(*o, arc, L);
    double d = o->distanceToArc(arc.base, arc.params, L);
    SCOPED_TRACE("trial " + std::to_string(t) + " sampled " + std::to_string(sampled) + " got " + std::to_string(d));
    if (sampled <= 0) {
      ++overlap;
      EXPECT_LE(d, 0.0);
    } else {
      EXPECT_LE(d, sampled + 1e-12);                  // no false "clear"
      EXPECT_GE(d, sampled - spacing - tol - 1e-12);  // within the stated tolerance
    }
    if (std::abs(sampled) < 0.02) ++near;
    // The decision at thresholds around the distance agrees with the sampled minimum.
    for (double thr : {0.0, 0.005, 0.01, sampled - 1e-4, sampled + 1e-4}) {
      if (thr < 0) continue;
      bool closer = o->arcCloserThan(arc.base, arc.params, L, thr);
      if (sampled < thr) {
        EXPECT_TRUE(closer) << "threshold " << thr;
      }
      if (sampled - spacing > thr + tol) {
        EXPECT_FALSE(closer) << "threshold " << thr;
      }
    }
  }
  // The trials must include close calls and overlaps for the comparison to mean anything.
  EXPECT_GT(near, trials / 20);
  EXPECT_GT(overlap, trials / 50);
}

TEST(ObstacleShapes, BoxArcDistanceMatchesDenseSampling) {
  Scene s;
  checkArcs(
      s, [&] { return s.box(); }, 400, kArcDistanceTolerance);
}

TEST(ObstacleShapes, CapsuleArcDistanceMatchesDenseSampling) {
  Scene s;
  checkArcs(
      s, [&] { return s.capsule(); }, 400, kArcDistanceTolerance);
}

TEST(ObstacleShapes, DegenerateCapsuleIsASphere) {
  Scene s;
  checkArcs(
      s, [&] { return s.capsule(true); }, 200, 1e-9);
  for (int t = 0; t < 200; ++t) {
    Eigen::Vector3d a = s.point();
    double r = s.uniform(0.01, 0.1);
    Capsule c(a, a, r);
    Sphere sphere(a, r);
    Arc arc = s.arc();
    EXPECT_NEAR(c.distanceToArc(arc.base, arc.params, s.robot.sections[0].L),
                sphere.distanceToArc(arc.base, arc.params, s.robot.sections[0].L), 1e-12);
    Eigen::Vector3d p = s.point(), q = s.point();
    EXPECT_NEAR(c.distanceToSegment(p, q), sphere.distanceToSegment(p, q), 1e-12);
  }
}

TEST(ObstacleShapes, PointCloudArcDistanceIsExact) {
  Scene s;
  checkArcs(
      s, [&] { return s.cloud(); }, 150, 0.0);
}

TEST(ObstacleShapes, PointsOnTheArmCollide) {
  Scene s;
  for (int t = 0; t < 50; ++t) {
    Arc arc = s.arc();
    std::vector<Eigen::Vector3d> pts;
    for (int k = 0; k < 5; ++k)
      pts.push_back(applyFrame(arc.base, sectionPoint(arc.params, s.robot.sections[0].L, s.unit(s.rng))));
    for (int k = 0; k < 200; ++k) pts.push_back(s.point());
    PointCloud cloud(pts, 0.001);
    EXPECT_NEAR(cloud.distanceToArc(arc.base, arc.params, s.robot.sections[0].L), -0.001, 1e-9);
    EXPECT_TRUE(cloud.arcCloserThan(arc.base, arc.params, s.robot.sections[0].L, 0.0));
  }
}

TEST(ObstacleShapes, EmptyPointCloudIsNowhere) {
  PointCloud empty({}, 0.01);
  Scene s;
  Arc arc = s.arc();
  EXPECT_EQ(empty.distanceToArc(arc.base, arc.params, s.robot.sections[0].L), std::numeric_limits<double>::infinity());
  EXPECT_FALSE(empty.arcCloserThan(arc.base, arc.params, s.robot.sections[0].L, 1.0));
  EXPECT_EQ(empty.distanceToSegment({0, 0, 0}, {1, 0, 0}), std::numeric_limits<double>::infinity());
  EXPECT_EQ(empty.distanceToPoint({0, 0, 0}), std::numeric_limits<double>::infinity());
  EXPECT_FALSE(empty.coversBox({0, 0, 0}, 0.005, 1.0));
  ObstacleList obs = {std::make_shared<PointCloud>(std::vector<Eigen::Vector3d>{}, 0.01)};
  EXPECT_FALSE(inCollision(forwardKinematics(ArmLengths(3), s.robot), s.robot, obs, 0.1));
}

// Segments (the joint segment when sigma > 0) and points against dense sampling.
TEST(ObstacleShapes, SegmentAndPointDistancesMatchSampling) {
  Scene s;
  for (int kind = 0; kind < 3; ++kind)
    for (int t = 0; t < 150; ++t) {
      auto o = kind == 0 ? s.box() : kind == 1 ? s.capsule() : s.cloud();
      Eigen::Vector3d a = s.point(), b = t % 7 == 0 ? a : Eigen::Vector3d(a + 0.3 * (s.point() - s.point()));
      const int n = 20000;
      double sampled = std::numeric_limits<double>::infinity();
      for (int k = 0; k <= n; ++k) sampled = std::min(sampled, reference(*o, a + (double(k) / n) * (b - a)));
      double d = o->distanceToSegment(a, b);
      SCOPED_TRACE("kind " + std::to_string(kind) + " trial " + std::to_string(t));
      if (sampled <= 0) {
        EXPECT_LE(d, 0.0);
      } else {
        EXPECT_LE(d, sampled + 1e-12);
        EXPECT_GE(d, sampled - (b - a).norm() / (2.0 * n) - 1e-12);
      }
      Eigen::Vector3d p = s.point(), g;
      EXPECT_NEAR(o->distanceToPoint(p), reference(*o, p), 1e-12);
      EXPECT_NEAR(o->distanceAndGradient(p, &g), reference(*o, p), 1e-12);
      // The gradient is the derivative of the distance (away from kinks).
      const double h = 1e-7;
      Eigen::Vector3d fd;
      for (int i = 0; i < 3; ++i) {
        Eigen::Vector3d e = Eigen::Vector3d::Unit(i) * h;
        fd[i] = (reference(*o, p + e) - reference(*o, p - e)) / (2 * h);
      }
      EXPECT_NEAR(g.norm(), 1.0, 1e-9);
      if (std::abs(fd.norm() - 1.0) < 1e-4) {
        EXPECT_LT((fd - g).norm(), 1e-4);
      }
    }
}

// Rotated boxes: a box rotated by q equals the unrotated box seen from rotated points.
TEST(ObstacleShapes, RotatedBoxIsTheRotatedFrame) {
  Scene s;
  for (int t = 0; t < 200; ++t) {
    Eigen::Quaterniond q = s.rotation();
    Eigen::Vector3d c = s.point(), h(0.1, 0.02, 0.05);
    Box rotated(c, h, q), plain(Eigen::Vector3d::Zero(), h);
    Eigen::Vector3d p = s.point();
    EXPECT_NEAR(rotated.distanceToPoint(p), plain.distanceToPoint(q.conjugate() * (p - c)), 1e-12);
  }
  // A 45-degree turn about z: the corner now points along x.
  Box turned(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, 0.1, 0.1),
             Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ())));
  EXPECT_NEAR(turned.distanceToPoint({0.2, 0, 0}), 0.2 - 0.1 * std::sqrt(2.0), 1e-12);
  // A non-unit quaternion is normalized.
  Box scaled(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, 0.1, 0.1),
             Eigen::Quaterniond(2 * std::cos(M_PI / 8), 0, 0, 2 * std::sin(M_PI / 8)));
  EXPECT_NEAR(scaled.distanceToPoint({0.2, 0, 0}), 0.2 - 0.1 * std::sqrt(2.0), 1e-12);
}

// coversBox is conservative: when it says covered, a dense grid of the cube is covered.
TEST(ObstacleShapes, CoversBoxIsConservative) {
  Scene s;
  int covered = 0;
  for (int kind = 0; kind < 3; ++kind)
    for (int t = 0; t < 300; ++t) {
      auto o = kind == 0 ? s.box() : kind == 1 ? s.capsule() : s.cloud(3000);
      const double e = 0.005, margin = t % 2 ? 0.0 : 0.01;
      Eigen::Vector3d c = s.point();
      if (kind == 1) c = static_cast<const Capsule&>(*o).a() + Eigen::Vector3d(s.uniform(-0.03, 0.03), 0, 0);
      if (kind == 2)
        c = static_cast<const PointCloud&>(*o).points()[t] + Eigen::Vector3d(0, 0, s.uniform(-0.005, 0.005));
      if (!o->coversBox(c, e, margin)) continue;
      ++covered;
      for (int i = 0; i <= 10; ++i)
        for (int j = 0; j <= 10; ++j)
          for (int k = 0; k <= 10; ++k) {
            Eigen::Vector3d p = c + e * Eigen::Vector3d(i / 5.0 - 1, j / 5.0 - 1, k / 5.0 - 1);
            ASSERT_LT(reference(*o, p), margin) << "kind " << kind;
          }
    }
  EXPECT_GT(covered, 30);  // the positive answers are exercised
}

// The whole-arm check with a joint offset: the joint segment counts.
TEST(ObstacleShapes, JointSegmentCounts) {
  RobotDescription robot;
  eachSection(robot, [&](SectionGeometry& s) { s.sigma = 0.03; });
  ArmPose pose = forwardKinematics(ArmLengths(3), robot);  // straight up: sections 0..0.15, joint to 0.18, ...
  Eigen::Vector3d mid = pose.section_end[0].p + Eigen::Vector3d(0, 0, 0.015);
  ObstacleList box = {std::make_shared<Box>(mid + Eigen::Vector3d(0.012, 0, 0), Eigen::Vector3d(0.01, 0.01, 0.005))};
  ObstacleList capsule = {
      std::make_shared<Capsule>(mid + Eigen::Vector3d(0.012, -0.05, 0), mid + Eigen::Vector3d(0.012, 0.05, 0), 0.01)};
  ObstacleList cloud = {
      std::make_shared<PointCloud>(std::vector<Eigen::Vector3d>{mid + Eigen::Vector3d(0.012, 0, 0)}, 0.01)};
  for (const ObstacleList* obs : {&box, &capsule, &cloud}) {
    EXPECT_FALSE(inCollision(pose, robot, *obs, 0.0));
    EXPECT_TRUE(inCollision(pose, robot, *obs, 0.003));
  }
}

}  // namespace

// A cloud's lower bounds within a precision: never above the sampled minimum, never further below it than the
// precision allows (plus the sampling's spacing); below a cap exact, beyond it at least the cap. Its nearest
// ball: the point a brute force over the cloud finds nearest the arc, when that lies within the cap.
TEST(ObstacleShapes, PointCloudBoundsWithinTheirPrecisionAndTheNearestBall) {
  Scene s;
  const double L = s.robot.sections[0].L, spacing = L / (2.0 * kArcSamples);
  int sharp = 0, coarse = 0, capped = 0, balls = 0;
  for (int t = 0; t < 150; ++t) {
    Arc arc = s.arc();
    s.anchor = applyFrame(arc.base, sectionPoint(arc.params, L, s.unit(s.rng)));
    auto o = s.cloud();
    s.anchor.reset();
    const auto& cloud = dynamic_cast<const PointCloud&>(*o);
    const double sampled = sampledArc(*o, arc, L);
    SCOPED_TRACE("trial " + std::to_string(t) + " sampled " + std::to_string(sampled));
    const double floor = 0.002 * (t % 3);
    DistancePrecision p{1e-5, 0.25, floor};
    const double bound = o->arcDistanceLowerBound(arc.base, arc.params, L, p);
    EXPECT_LE(bound, sampled + 1e-12);
    EXPECT_GE(bound, sampled - spacing - std::max(p.absolute, p.relative * (sampled - floor)) - 1e-9);
    (sampled - floor < 0.004 ? sharp : coarse) += 1;
    DistancePrecision below;
    below.cap = s.uniform(0.0, 0.05);
    const double under = o->arcDistanceLowerBound(arc.base, arc.params, L, below);
    if (sampled - spacing > below.cap) {
      EXPECT_GE(under, below.cap - 1e-12);
      ++capped;
    } else if (sampled < below.cap) {
      EXPECT_NEAR(under, o->distanceToArc(arc.base, arc.params, L), 1e-12);
    }
    const std::optional<NearestBall> ball = o->nearestBallToArc(arc.base, arc.params, L, below.cap);
    ASSERT_TRUE(ball.has_value());
    if (sampled - spacing > below.cap) {
      EXPECT_FALSE(ball->within);
    }
    if (sampled < below.cap) {
      ASSERT_TRUE(ball->within);
      ++balls;
      EXPECT_EQ(ball->radius, cloud.radius());
      // The ball's distance is the cloud's.
      const Sphere as_ball(ball->centre, ball->radius);
      EXPECT_NEAR(as_ball.distanceToArc(arc.base, arc.params, L), o->distanceToArc(arc.base, arc.params, L), 1e-9);
    }
  }
  EXPECT_GT(sharp, 10);
  EXPECT_GT(coarse, 10);
  EXPECT_GT(capped, 10);
  EXPECT_GT(balls, 10);
  // Other kinds have no stand-in: they are their own.
  EXPECT_FALSE(s.box()->nearestBallToArc(Frame{}, ArcParams{}, L, 1.0).has_value());
}
