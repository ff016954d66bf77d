// Preparing a point cloud (docs/obstacles.md): duplicate removal and voxel downsampling against
// plain references, the distance field against the exact transform by brute force, and the same
// field and cloud however many threads build them.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <set>

#include "roadmap/collision/cloud_downsample.h"
#include "roadmap/collision/distance_field.h"
#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/util/thread_pool.h"

using namespace roadmap;

namespace {

// Clouds with exact repeats (also as -0 against 0), points on voxel faces and pairs placed
// symmetrically about a voxel centre (equal distances to it).
std::vector<Eigen::Vector3d> awkwardCloud(std::mt19937_64& rng, size_t n, double voxel) {
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::uniform_int_distribution<int> cell(-30, 30);
  std::vector<Eigen::Vector3d> pts;
  while (pts.size() < n) {
    switch (rng() % 5) {
      case 0:
        pts.emplace_back(u(rng), u(rng), u(rng));
        break;
      case 1:
        if (!pts.empty()) pts.push_back(pts[rng() % pts.size()]);
        break;
      case 2:
        pts.emplace_back(0.0, -0.0, u(rng));
        pts.emplace_back(-0.0, 0.0, pts.back().z());
        break;
      case 3:
        pts.emplace_back(cell(rng) * voxel, cell(rng) * voxel, u(rng));
        break;
      default: {
        const Eigen::Vector3d c = voxel * (Eigen::Vector3d(cell(rng), cell(rng), cell(rng)).array() + 0.5).matrix();
        const Eigen::Vector3d d(voxel / 4, voxel / 8, 0);
        pts.push_back(c + d);
        pts.push_back(c - d);
      }
    }
  }
  return pts;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expectSamePoints(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(sameBits(a[i][k], b[i][k])) << "point " << i;
}

float roundedDownToFloat(double x) {
  float f = static_cast<float>(x);
  return f > x ? std::nextafter(f, -INFINITY) : f;
}

void expectSameField(const DistanceField& a, const DistanceField& b) {
  ASSERT_EQ(a.dims(), b.dims());
  ASSERT_EQ(a.origin(), b.origin());
  ASSERT_EQ(a.voxelSize(), b.voxelSize());
  const Eigen::Vector3i n = a.dims();
  for (int z = 0; z < n[2]; ++z)
    for (int y = 0; y < n[1]; ++y)
      for (int x = 0; x < n[0]; ++x) {
        const Eigen::Vector3d c = a.origin() + a.voxelSize() * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5);
        ASSERT_TRUE(sameBits(a.lowerBound(c), b.lowerBound(c)) && sameBits(a.upperBound(c), b.upperBound(c)))
            << "voxel " << x << " " << y << " " << z;
      }
}

}  // namespace

TEST(CloudPrepare, DuplicateRemovalKeepsTheFirstOfEachPointInInputOrder) {
  std::mt19937_64 rng(11);
  for (size_t n : {1, 2, 50, 5000, 40000}) {
    const auto pts = awkwardCloud(rng, n, 0.01);
    std::set<std::array<double, 3>> seen;
    std::vector<Eigen::Vector3d> expected;
    for (const Eigen::Vector3d& p : pts)
      if (seen.insert({p.x() + 0.0, p.y() + 0.0, p.z() + 0.0}).second) expected.push_back(p);
    if (n >= 50) {  // the clouds do repeat points
      ASSERT_LT(expected.size(), pts.size() * 9 / 10);
    }
    expectSamePoints(withoutDuplicates(pts), expected);
  }
}

TEST(CloudPrepare, VoxelDownsamplingKeepsTheFirstPointNearestEachVoxelCentreInInputOrder) {
  std::mt19937_64 rng(12);
  for (double voxel : {0.003, 0.01, 0.05}) {
    const auto pts = awkwardCloud(rng, 20000, voxel);
    std::map<std::array<int64_t, 3>, std::pair<double, size_t>> best;  // voxel: distance, first nearest point
    for (size_t i = 0; i < pts.size(); ++i) {
      std::array<int64_t, 3> key;
      Eigen::Vector3d centre;
      for (int k = 0; k < 3; ++k) {
        const double c = std::floor(pts[i][k] / voxel);
        key[k] = static_cast<int64_t>(c);
        centre[k] = voxel * (c + 0.5);
      }
      const double d2 = (pts[i] - centre).squaredNorm();
      auto [it, fresh] = best.try_emplace(key, d2, i);
      if (!fresh && d2 < it->second.first) it->second = {d2, i};
    }
    std::vector<size_t> kept;
    for (const auto& [key, b] : best) kept.push_back(b.second);
    std::sort(kept.begin(), kept.end());
    std::vector<Eigen::Vector3d> expected;
    for (size_t i : kept) expected.push_back(pts[i]);
    ASSERT_LT(expected.size(), pts.size());
    expectSamePoints(downsampleToVoxels(pts, voxel), expected);
  }
}

TEST(CloudPrepare, FieldIsTheExactTransformOfItsOccupiedVoxels) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (size_t n : {1, 7, 60, 400}) {
    std::vector<Eigen::Vector3d> pts(n);
    for (auto& p : pts) p = {u(rng), 0.5 * u(rng), 0.25 * u(rng)};  // sparse: many lines hold no point
    DistanceFieldOptions o;
    o.region = Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-1), Eigen::Vector3d::Constant(1));
    o.voxel_size = 0.011;
    auto field = DistanceField::build(pts, o, 0.05);
    ASSERT_TRUE(field);
    const Eigen::Vector3i dims = field->dims();
    const double s = field->voxelSize();
    std::set<std::array<int, 3>> occupied;
    for (const Eigen::Vector3d& p : pts) {
      const Eigen::Vector3d v = ((p - field->origin()) / s).array().floor();
      occupied.insert({int(v.x()), int(v.y()), int(v.z())});
    }
    for (int z = 0; z < dims[2]; ++z)
      for (int y = 0; y < dims[1]; ++y)
        for (int x = 0; x < dims[0]; ++x) {
          long d2 = -1;
          for (const auto& o : occupied) {
            const long e = long(o[0] - x) * (o[0] - x) + long(o[1] - y) * (o[1] - y) + long(o[2] - z) * (o[2] - z);
            if (d2 < 0 || e < d2) d2 = e;
          }
          const double grid = roundedDownToFloat(std::sqrt(double(d2)) * s);
          const Eigen::Vector3d c = field->origin() + s * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5);
          // docs/obstacles.md: upperBound = D (1 + 1e-6) + sqrt(3) s + 1e-6 inside the grid.
          ASSERT_EQ(field->upperBound(c), grid * (1 + 1e-6) + std::sqrt(3.0) * s + 1e-6) << x << " " << y << " " << z;
        }
  }
}

TEST(CloudPrepare, FieldAndCloudAreTheSameOnOneOrManyThreads) {
  std::mt19937_64 rng(14);
  ThreadPool one(1), two(2), five(5);
  std::uniform_real_distribution<double> u(-0.45, 0.45);
  for (int trial = 0; trial < 4; ++trial) {
    auto pts = awkwardCloud(rng, 3000 + 4000 * trial, 0.01);
    pts = withoutDuplicates(std::move(pts));
    DistanceFieldOptions o;
    // The region cuts through the cloud: points beyond it mark faces.
    o.region = Eigen::AlignedBox3d(Eigen::Vector3d(-0.25, -0.3, -0.2), Eigen::Vector3d(0.3, 0.2, 0.25));
    o.voxel_size = 0.004 + 0.002 * trial;
    auto alone = DistanceField::build(pts, o, 0.1);
    ASSERT_TRUE(alone);
    for (ThreadPool* pool : {&one, &two, &five}) {
      o.pool = pool;
      auto shared = DistanceField::build(pts, o, 0.1);
      ASSERT_TRUE(shared);
      expectSameField(*alone, *shared);
    }
    o.pool = nullptr;
    const PointCloud serial(pts, 0.005, o);
    o.pool = &two;
    const PointCloud parallel(pts, 0.005, o);
    ASSERT_TRUE(serial.field() && parallel.field());
    expectSameField(*serial.field(), *parallel.field());
    EXPECT_EQ(serial.bytes(), parallel.bytes());
    EXPECT_EQ(serial.bounds().min(), parallel.bounds().min());
    EXPECT_EQ(serial.bounds().max(), parallel.bounds().max());
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d p(u(rng), u(rng), u(rng));
      ASSERT_TRUE(sameBits(serial.distanceToPoint(p), parallel.distanceToPoint(p)));
      ASSERT_TRUE(sameBits(serial.distanceToSegment(p, -p), parallel.distanceToSegment(p, -p)));
    }
  }
}

TEST(CloudPrepare, FieldPastItsDeadlineIsNotBuiltOnManyThreads) {
  std::mt19937_64 rng(15);
  ThreadPool two(2);
  DistanceFieldOptions o;
  o.region = Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-1), Eigen::Vector3d::Constant(1));
  o.voxel_size = 0.005;
  o.pool = &two;
  o.deadline = Deadline(Deadline::Clock::now() - std::chrono::milliseconds(1));
  EXPECT_FALSE(DistanceField::build(awkwardCloud(rng, 1000, 0.01), o, 0.1));
}
