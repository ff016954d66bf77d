// The exact distance of a point to an arc and the arm's collision check, joint segments included, against
// dense sampling.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>

#include "arm_setup.h"
#include "roadmap/collision/obstacles.h"
#include "roadmap/model/discretization.h"
#include "roadmap/model/kinematics.h"

using namespace roadmap;

TEST(Obstacles, ExactArcDistanceAgreesWithDenseSampling) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> th(-M_PI, M_PI), ph(0.0, 1.03 * M_PI), x(-0.3, 0.3);
  RobotDescription robot;
  for (int i = 0; i < 3000; ++i) {
    ArcParams arc{th(rng), i % 50 == 0 ? 0.0 : ph(rng)};
    Frame base;
    base.R = Eigen::AngleAxisd(th(rng), Eigen::Vector3d(x(rng), x(rng), x(rng) + 0.5).normalized()).toRotationMatrix();
    base.p = {x(rng), x(rng), x(rng)};
    Eigen::Vector3d q(x(rng), x(rng), x(rng));
    if (i % 7 == 0)  // on or near the arc
      q = applyFrame(base, sectionPoint(arc, robot.sections[0].L, std::uniform_real_distribution<double>(0, 1)(rng))) +
          Eigen::Vector3d(x(rng), x(rng), x(rng)) * 0.01;
    double exact = pointToArcDistance(q, base, arc, robot.sections[0].L);
    double sampled = 1e300;
    const int n = 20000;
    for (int k = 0; k <= n; ++k)
      sampled = std::min(sampled, (applyFrame(base, sectionPoint(arc, robot.sections[0].L, double(k) / n)) - q).norm());
    ASSERT_LE(exact, sampled + 1e-12) << i;
    ASSERT_GE(exact, sampled - robot.sections[0].L / n) << i;  // sampling misses at most half a step
  }
}

TEST(Obstacles, CollisionCheckAgreesWithDenseSamplingIncludingJoints) {
  RobotDescription robot;
  eachSection(robot, [&](SectionGeometry& s) { s.sigma = 0.03; });  // straight joint segments between sections
  eachSection(robot, [&](SectionGeometry& s) { s.gamma = 0.4; });
  SampleSet samples(robot, Discretization{});
  std::mt19937_64 rng(21);
  std::uniform_int_distribution<int> s(0, samples.section(0).size() - 1);
  std::uniform_real_distribution<double> x(-0.4, 0.4), r(0.005, 0.1);
  int hits = 0, misses = 0;
  for (int i = 0; i < 3000; ++i) {
    SectionOrdinals o{{s(rng), s(rng), s(rng)}};
    ArmPose pose = forwardKinematics(samples.lengths(o), robot);
    Eigen::Vector3d c(x(rng), x(rng), x(rng) + 0.1);
    if (i % 3 == 0) {  // next to a joint segment (each joint in turn), where only the segment can touch
      const Frame& e = pose.section_end[(i / 3) % 3];
      c = e.p + 0.5 * robot.sections[0].sigma * e.R.col(2) + Eigen::Vector3d(x(rng), x(rng), x(rng)) * 0.05;
    }
    Sphere sphere(c, r(rng));
    double clearance = 1e300;
    const int n = 2000;
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j <= n; ++j)
        clearance = std::min(
            clearance, sphere.distanceToPoint(applyFrame(
                           pose.section_base[k], sectionPoint(pose.arcs[k], robot.sections[0].L, double(j) / n))));
      const Frame& e = pose.section_end[k];
      for (int j = 0; j <= n; ++j)
        clearance =
            std::min(clearance, sphere.distanceToPoint(e.p + robot.sections[0].sigma * double(j) / n * e.R.col(2)));
    }
    ObstacleList obs = {std::make_shared<Sphere>(sphere)};
    bool exact = inCollision(pose, robot, obs, 0.0);
    if (clearance < -1e-9) {
      EXPECT_TRUE(exact) << i;
      ++hits;
    } else if (clearance > robot.sections[0].L / n) {
      EXPECT_FALSE(exact) << i;
      ++misses;
    }
  }
  EXPECT_GT(hits, 200);
  EXPECT_GT(misses, 200);
}
