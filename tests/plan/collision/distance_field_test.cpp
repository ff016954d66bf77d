// The point cloud's distance field (docs/obstacles.md): its bound against brute force over the
// cloud, and the cloud's answers with and without the field (the field only accelerates).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "roadmap/collision/distance_field.h"
#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/model/kinematics.h"

using namespace roadmap;

namespace {

double bruteForce(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& q) {
  double best = INFINITY;
  for (const Eigen::Vector3d& p : pts) best = std::min(best, (p - q).squaredNorm());
  return std::sqrt(best);
}

// Clustered clouds (a few blobs and a plane patch), as sensors see surfaces, in [-0.4, 0.4]^3.
std::vector<Eigen::Vector3d> randomCloud(std::mt19937_64& rng, size_t n) {
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  std::normal_distribution<double> g(0.0, 0.03);
  std::vector<Eigen::Vector3d> centres;
  for (int k = 0; k < 4; ++k) centres.emplace_back(u(rng), u(rng), u(rng));
  std::vector<Eigen::Vector3d> pts;
  for (size_t i = 0; i < n; ++i) {
    if (i % 3 == 0)
      pts.emplace_back(u(rng), u(rng), -0.2);  // a table top
    else
      pts.push_back(centres[i % centres.size()] + Eigen::Vector3d(g(rng), g(rng), g(rng)));
  }
  return pts;
}

DistanceFieldOptions optionsFor(double voxel, const Eigen::AlignedBox3d& region) {
  DistanceFieldOptions o;
  o.region = region;
  o.voxel_size = voxel;
  return o;
}

TEST(DistanceField, BoundNeverExceedsTheDistanceAndIsTight) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int trial = 0; trial < 6; ++trial) {
    const auto pts = randomCloud(rng, 300 + 200 * trial);
    const double voxel = 0.004 + 0.003 * trial;
    // The region cuts through the cloud: points outside it are seeded on its faces.
    const Eigen::AlignedBox3d region(Eigen::Vector3d(-0.35, -0.3, -0.25), Eigen::Vector3d(0.3, 0.35, 0.3));
    auto field = DistanceField::build(pts, optionsFor(voxel, region), 0.1);
    ASSERT_TRUE(field);
    EXPECT_DOUBLE_EQ(field->voxelSize(), voxel);
    const double diagonal = std::sqrt(3.0) * voxel;
    // Tightness is measured against the points inside the grid, away from the faces beyond which
    // points lie (there the bound is the distance to the face).
    const Eigen::AlignedBox3d grid(field->origin(), field->origin() + voxel * field->dims().cast<double>());
    std::vector<Eigen::Vector3d> inner;
    for (const Eigen::Vector3d& p : pts)
      if ((p.array() >= grid.min().array()).all() && (p.array() < grid.max().array()).all()) inner.push_back(p);
    ASSERT_LT(inner.size(), pts.size());
    int inside = 0;
    for (int k = 0; k < 4000; ++k) {
      const Eigen::Vector3d q(u(rng), u(rng), u(rng));
      const double exact = bruteForce(pts, q), bound = field->lowerBound(q), upper = field->upperBound(q);
      EXPECT_LE(bound, exact) << "trial " << trial << " query " << q.transpose();
      EXPECT_GE(upper, exact) << "trial " << trial << " query " << q.transpose();
      if (bound == -INFINITY) {
        EXPECT_EQ(upper, INFINITY);
        continue;
      }
      ++inside;
      // The grid distance is the distance between two voxel centres, each within half a diagonal
      // of the query and of the nearest inner point: within a diagonal of that point's distance.
      const double inner_distance = bruteForce(inner, q);
      EXPECT_LE(upper, inner_distance + 2 * diagonal + 1e-6) << "trial " << trial;
      const double face = std::min((q - grid.min()).minCoeff(), (grid.max() - q).minCoeff());
      if (face > inner_distance) {
        EXPECT_GE(bound, inner_distance - 2 * diagonal - 1e-6) << "trial " << trial;
      }
    }
    EXPECT_GT(inside, 300);
  }
}

TEST(DistanceField, VoxelCentresAreWithinHalfADiagonal) {
  // At a voxel centre the query's own half diagonal is zero: the grid distance is within half a
  // diagonal (the nearest point's offset in its voxel) of the exact distance, with every point
  // inside the grid.
  std::mt19937_64 rng(11);
  const auto pts = randomCloud(rng, 800);
  const Eigen::AlignedBox3d region(Eigen::Vector3d::Constant(-1.0), Eigen::Vector3d::Constant(1.0));
  const double voxel = 0.006;
  auto field = DistanceField::build(pts, optionsFor(voxel, region), 0.1);
  ASSERT_TRUE(field);
  const double half = 0.5 * std::sqrt(3.0) * voxel;
  std::uniform_int_distribution<int> pick(0, 1 << 30);
  const Eigen::Vector3i n = field->dims();
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector3i idx(pick(rng) % n.x(), pick(rng) % n.y(), pick(rng) % n.z());
    const Eigen::Vector3d c = field->origin() + voxel * (idx.cast<double>() + Eigen::Vector3d::Constant(0.5));
    const double grid = field->lowerBound(c) + 2 * half + 1e-9;
    const double exact = bruteForce(pts, c);
    EXPECT_LE(grid, exact + half + 1e-6);
    EXPECT_GE(grid, exact - half - 1e-6);
  }
}

TEST(DistanceField, RespectsTheByteLimitWithCoarserVoxels) {
  std::mt19937_64 rng(3);
  const auto pts = randomCloud(rng, 500);
  const Eigen::AlignedBox3d region(Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5));
  DistanceFieldOptions o = optionsFor(0.004, region);
  o.max_bytes = 1 << 20;
  auto field = DistanceField::build(pts, o, 0.1);
  ASSERT_TRUE(field);
  EXPECT_GT(field->voxelSize(), 0.004);
  EXPECT_LE(field->bytes(), o.max_bytes + sizeof(DistanceField));
  o.max_bytes = 64;  // not even the coarsest voxels fit: no field, and the cloud still answers exactly
  EXPECT_FALSE(DistanceField::build(pts, o, 0.1));
  PointCloud cloud(pts, 0.01, o);
  EXPECT_EQ(cloud.field(), nullptr);
  EXPECT_NEAR(cloud.distanceToPoint(Eigen::Vector3d::Zero()), bruteForce(pts, Eigen::Vector3d::Zero()) - 0.01, 1e-12);
}

TEST(DistanceField, NoFieldWithoutARegionOrWhenTheCloudIsFar) {
  const std::vector<Eigen::Vector3d> pts = {{5, 5, 5}, {5.1, 5, 5}};
  EXPECT_FALSE(DistanceField::build(pts, DistanceFieldOptions{}, 0.1));
  const Eigen::AlignedBox3d region(Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5));
  EXPECT_FALSE(DistanceField::build(pts, optionsFor(0.01, region), 0.1));
}

// Arcs of the default robot in random frames near the cloud.
struct RandomArc {
  Frame base;
  ArcParams arc;
};
RandomArc randomArc(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.35, 0.35), a(-M_PI, M_PI), phi(0.0, 2.5);
  RandomArc r;
  r.base.p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  r.base.R = Eigen::AngleAxisd(a(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
  r.arc.theta = a(rng);
  r.arc.phi = phi(rng);
  return r;
}

TEST(DistanceField, CloudAnswersAreTheSameWithAndWithoutTheField) {
  std::mt19937_64 rng(5);
  const auto pts = randomCloud(rng, 3000);
  const double radius = 0.006, L = 0.15;
  const Eigen::AlignedBox3d region(Eigen::Vector3d::Constant(-0.45), Eigen::Vector3d::Constant(0.45));
  DistanceFieldOptions with;
  with.region = region;
  const PointCloud plain(pts, radius), fielded(pts, radius, with);
  ASSERT_EQ(plain.field(), nullptr);
  ASSERT_NE(fielded.field(), nullptr);
  std::uniform_real_distribution<double> t(0.0, 0.08), u(-0.45, 0.45);
  int closer = 0, clear = 0;
  for (int k = 0; k < 3000; ++k) {
    const RandomArc r = randomArc(rng);
    const double threshold = t(rng);
    const bool verdict = plain.arcCloserThan(r.base, r.arc, L, threshold);
    EXPECT_EQ(fielded.arcCloserThan(r.base, r.arc, L, threshold), verdict) << k;
    (verdict ? closer : clear) += 1;
    EXPECT_EQ(fielded.distanceToArc(r.base, r.arc, L), plain.distanceToArc(r.base, r.arc, L)) << k;
    const Eigen::Vector3d a(u(rng), u(rng), u(rng)), b = a + Eigen::Vector3d(t(rng), t(rng), t(rng));
    EXPECT_EQ(fielded.distanceToSegment(a, b), plain.distanceToSegment(a, b)) << k;
    EXPECT_EQ(fielded.fartherThan(a, threshold), plain.fartherThan(a, threshold)) << k;
    EXPECT_EQ(fielded.coversBox(a, 0.005, threshold), plain.coversBox(a, 0.005, threshold)) << k;
  }
  // Both verdicts occur often enough for the comparison to mean something.
  EXPECT_GT(closer, 300);
  EXPECT_GT(clear, 300);
}

TEST(DistanceField, BytesCountTheFieldAndTheTree) {
  std::mt19937_64 rng(9);
  const auto pts = randomCloud(rng, 2000);
  DistanceFieldOptions with;
  with.region = Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-0.45), Eigen::Vector3d::Constant(0.45));
  const PointCloud plain(pts, 0.005), fielded(pts, 0.005, with);
  EXPECT_GE(plain.bytes(), pts.size() * sizeof(Eigen::Vector3d));
  EXPECT_GE(fielded.bytes(), plain.bytes() + fielded.field()->bytes());
  const ObstacleList list = {std::make_shared<PointCloud>(pts, 0.005, with)};
  EXPECT_GE(obstacleBytes(list), fielded.bytes());
}

}  // namespace
