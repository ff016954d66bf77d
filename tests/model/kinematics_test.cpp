#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "arm_setup.h"
#include "roadmap/model/discretization.h"
#include "roadmap/model/kinematics.h"

using namespace roadmap;

namespace {

Eigen::Matrix4d rotZ(double a) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return m;
}
Eigen::Matrix4d rotY(double a) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return m;
}
Eigen::Matrix4d trans(const Eigen::Vector3d& v) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 1>(0, 3) = v;
  return m;
}

// The paper's eq. 4 as a product of elementary transforms, with the Rz(-theta) fix.
Eigen::Matrix4d elementaryProduct(const ArcParams& a, const RobotDescription& robot, double xi) {
  double lambda = robot.sections[0].L / a.phi;
  return rotZ(a.theta) * trans({lambda, 0, 0}) * rotY(xi * a.phi) * trans({-lambda, 0, 0}) * rotZ(-a.theta) *
         trans({0, 0, robot.sections[0].sigma}) * rotZ(robot.sections[0].gamma);
}

}  // namespace

TEST(Kinematics, ClosedFormEqualsElementaryProduct) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> theta(-M_PI, M_PI), phi(0.05, M_PI), xi(0.0, 1.0);
  RobotDescription robot;
  eachSection(robot, [&](SectionGeometry& s) { s.sigma = 0.02; });
  eachSection(robot, [&](SectionGeometry& s) { s.gamma = 0.3; });
  for (int i = 0; i < 2000; ++i) {
    ArcParams a{theta(rng), phi(rng)};
    double x = i % 10 == 0 ? 1.0 : xi(rng);
    Frame f = sectionTransform(a, robot.sections[0], x, true);
    Eigen::Matrix4d ref = elementaryProduct(a, robot, x);
    EXPECT_LT((f.R - ref.block<3, 3>(0, 0)).norm(), 1e-12) << "theta " << a.theta << " phi " << a.phi;
    EXPECT_LT((f.p - ref.block<3, 1>(0, 3)).norm(), 1e-12) << "theta " << a.theta << " phi " << a.phi;
  }
}

TEST(Kinematics, SeriesBranchIsContinuousAndExact) {
  // Around the branch point the series and the direct formulas must agree to double precision.
  for (double x : {1e-12, 1e-8, 1e-5, 9.99e-4, 1.0001e-3, 2e-3}) {
    long double lx = x, h = std::sin(lx / 2);
    long double vers = 2 * h * h / lx, sinc = std::sin(lx) / lx;  // no cancellation in these forms
    EXPECT_NEAR(versineOverX(x), static_cast<double>(vers), 4e-16 * x) << x;
    EXPECT_NEAR(sincX(x), static_cast<double>(sinc), 4e-16) << x;
  }
  EXPECT_EQ(versineOverX(0.0), 0.0);
  EXPECT_EQ(sincX(0.0), 1.0);
  // A straight section is a segment of length L along z.
  RobotDescription robot;
  Frame f = sectionTransform(ArcParams{0.0, 0.0}, robot.sections[0], 1.0, true);
  EXPECT_DOUBLE_EQ(f.p.z(), robot.sections[0].L);
  EXPECT_EQ(f.p.x(), 0.0);
  EXPECT_TRUE(f.R.isIdentity(0.0));
}

TEST(Kinematics, ArcLengthIsPreservedAlongTheBackbone) {
  // Inextensible backbone: the polyline through many points has length ~L for any bending.
  RobotDescription robot;
  for (double phi : {0.0, 1e-9, 0.3, 1.5, M_PI}) {
    ArcParams a{0.7, phi};
    double len = 0;
    Eigen::Vector3d prev = sectionPoint(a, robot.sections[0].L, 0.0);
    for (int k = 1; k <= 2000; ++k) {
      Eigen::Vector3d p = sectionPoint(a, robot.sections[0].L, k / 2000.0);
      len += (p - prev).norm();
      prev = p;
    }
    EXPECT_NEAR(len, robot.sections[0].L, 1e-6) << phi;
  }
}

TEST(Kinematics, CurveParametersOfSpecEq3) {
  // Hand-computed values of theta = atan2(sqrt3 l2, 2 l1 - l2), phi = 2 sqrt(l1^2 - l1 l2 + l2^2) / (r sqrt3).
  const double r = 0.0125;
  ArcParams a = arcFromLengths(0.01, 0.0, r);
  EXPECT_NEAR(a.theta, 0.0, 1e-15);
  EXPECT_NEAR(a.phi, 0.02 / (r * std::sqrt(3.0)), 1e-14);
  a = arcFromLengths(0.0, 0.01, r);
  EXPECT_NEAR(a.theta, 2 * M_PI / 3, 1e-15);
  a = arcFromLengths(0.01, 0.01, r);
  EXPECT_NEAR(a.theta, M_PI / 3, 1e-15);
  EXPECT_NEAR(a.phi, 0.02 / (r * std::sqrt(3.0)), 1e-14);
  a = arcFromLengths(-0.01, 0.0, r);
  EXPECT_NEAR(a.theta, M_PI, 1e-15);  // theta in (-pi, pi]
  // Homogeneous: scaling the lengths scales phi and keeps the plane.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> l(-0.03, 0.03);
  for (int i = 0; i < 1000; ++i) {
    double l1 = l(rng), l2 = l(rng);
    ArcParams x = arcFromLengths(l1, l2, r), y = arcFromLengths(0.5 * l1, 0.5 * l2, r);
    EXPECT_NEAR(y.phi, 0.5 * x.phi, 1e-12);
    EXPECT_NEAR(y.theta, x.theta, 1e-12);
  }
}

TEST(Discretization, DefaultGridHas688SamplesInRowMajorOrder) {
  RobotDescription robot;
  Discretization disc;
  SampleSet set(robot, disc);
  const SectionSamples& samples = set.section(0);
  ASSERT_EQ(samples.size(), 688);
  for (int i = 1; i < 3; ++i) EXPECT_EQ(set.section(i).size(), 688);
  EXPECT_EQ(set.configurationCount(), 325660672ull);
  // Independent recount of the valid grid points and of their row-major ranks.
  const double step = 0.0784 / 31;
  int rank = 0;
  for (int j1 = 0; j1 < 32; ++j1)
    for (int j2 = 0; j2 < 32; ++j2) {
      double l1 = -0.0392 + j1 * step, l2 = -0.0392 + j2 * step;
      double g = -0.5766 * l1 * l1 + 0.5789 * l1 * l2 - 0.5766 * l2 * l2 + 0.0007;
      if (std::abs(g) < 1e-12) continue;  // no grid point is that close to the boundary
      if (g >= 0) {
        ASSERT_EQ(samples.ordinalOf(j1, j2), rank);
        EXPECT_EQ(samples[rank].j1, j1);
        EXPECT_EQ(samples[rank].j2, j2);
        EXPECT_NEAR(samples[rank].l1, l1, 1e-15);
        ++rank;
      } else {
        EXPECT_EQ(samples.ordinalOf(j1, j2), -1);
      }
    }
  EXPECT_EQ(rank, 688);
}

TEST(Discretization, NoNanOrInfAnywhereOnTheGrid) {
  RobotDescription robot;
  eachSection(robot, [&](SectionGeometry& s) { s.sigma = 0.01; });
  const SampleSet set(robot, Discretization{});
  const SectionSamples& samples = set.section(0);
  int straight = 0;
  double max_phi = 0;
  for (int s = 0; s < samples.size(); ++s) {
    const SectionSample& x = samples[s];
    straight += x.arc.phi == 0.0;
    EXPECT_TRUE(std::isfinite(x.arc.theta) && std::isfinite(x.arc.phi));
    EXPECT_TRUE(x.transform.R.allFinite() && x.transform.p.allFinite());
    max_phi = std::max(max_phi, x.arc.phi);
    EXPECT_NEAR((x.transform.R.transpose() * x.transform.R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
  }
  // The paper fitted the ellipse to phi <= pi: the valid samples bend up to about pi.
  EXPECT_GT(max_phi, 0.95 * M_PI);
  EXPECT_LT(max_phi, 1.03 * M_PI);
  // The grid is symmetric and has 32 samples: no exact zero length, so no straight sample.
  EXPECT_EQ(straight, 0);
  Discretization odd_grid;
  setSamples(odd_grid, 33);
  const SampleSet odd_set(robot, odd_grid);
  const SectionSamples& odd = odd_set.section(0);
  bool has_straight = false;
  for (int s = 0; s < odd.size(); ++s) {
    has_straight |= odd[s].arc.phi == 0.0;
    EXPECT_TRUE(odd[s].transform.p.allFinite());
  }
  EXPECT_TRUE(has_straight);
}

TEST(Discretization, IdsRoundTripAndTipsMatchForwardKinematicsBitwise) {
  RobotDescription robot;
  SampleSet samples(robot, Discretization{});
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<uint32_t> id(0, static_cast<uint32_t>(samples.configurationCount() - 1));
  for (int i = 0; i < 5000; ++i) {
    uint32_t x = id(rng);
    SectionOrdinals o = samples.decode(x);
    ASSERT_EQ(samples.encode(o), x);
    ArmLengths lengths = samples.lengths(o);
    ArmPose pose = forwardKinematics(lengths, robot);
    Eigen::Vector3d tip = samples.tip(o);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(tip[k], pose.tip[k]);
    for (int s = 0; s < 3; ++s) {
      EXPECT_EQ(pose.arcs[s].phi, samples.section(s)[o.s[s]].arc.phi);
      EXPECT_EQ(pose.arcs[s].theta, samples.section(s)[o.s[s]].arc.theta);
    }
  }
}

TEST(Kinematics, SectionFramesChainThroughTheJoints) {
  // With sigma and gamma the next section starts sigma along the previous tip's z axis,
  // turned by gamma about it.
  RobotDescription robot;
  eachSection(robot, [&](SectionGeometry& s) { s.sigma = 0.02; });
  eachSection(robot, [&](SectionGeometry& s) { s.gamma = 0.7; });
  ArmLengths l = {{0.01, -0.02}, {0.02, 0.005}, {-0.01, 0.0}};
  ArmPose pose = forwardKinematics(l, robot);
  for (int i = 0; i + 1 < 3; ++i) {
    const Frame& end = pose.section_end[i];
    const Frame& next = pose.section_base[i + 1];
    EXPECT_LT((next.p - (end.p + robot.sections[0].sigma * end.R.col(2))).norm(), 1e-15);
    Eigen::Matrix3d rz = Eigen::AngleAxisd(robot.sections[0].gamma, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_LT((next.R - end.R * rz).norm(), 1e-14);
  }
}
