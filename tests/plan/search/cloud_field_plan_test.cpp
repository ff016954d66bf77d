// Plans with point clouds on a small roadmap: the distance field is only an accelerator (the same
// answers, bit for bit, as the k-d tree alone), and every motion of an answer is clear of the
// exact cloud under dense sampling (brute force over all points, no library distance code).
#include <gtest/gtest.h>

#include <random>

#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/motion/motion_check.h"
#include "roadmap/search/planner.h"
#include "small_roadmap.h"

using namespace roadmap;

namespace {

class CloudFieldPlanTest : public roadmap::testing::SmallRoadmapTest<> {
 protected:
  // The field over the roadmap's tips grown by 5 cm, as the request parser builds it.
  DistanceFieldOptions fieldOptions(double voxel) {
    DistanceFieldOptions o;
    o.region = Eigen::AlignedBox3d(rm().record().bbox_min.array() - 0.05, rm().record().bbox_max.array() + 0.05);
    o.voxel_size = voxel;
    return o;
  }
};

// A patch of a plane and two blobs on tips of random configurations.
std::vector<Eigen::Vector3d> sceneCloud(std::mt19937_64& rng, const Roadmap& rm) {
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::normal_distribution<double> g(0.0, 0.025);
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k < 300; ++k) pts.emplace_back(0.3 + 0.2 * u(rng), u(rng), 0.25 + 0.2 * u(rng));
  for (int b = 0; b < 2; ++b) {
    const Eigen::Vector3d c = rm.tip(static_cast<uint32_t>(rng() % rm.configurationCount()));
    for (int k = 0; k < 200; ++k) pts.push_back(c + Eigen::Vector3d(g(rng), g(rng), g(rng)));
  }
  return pts;
}

double bruteForce(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& q) {
  double best = INFINITY;
  for (const Eigen::Vector3d& p : pts) best = std::min(best, (p - q).squaredNorm());
  return std::sqrt(best);
}

// Smallest distance from the cloud's balls to the backbone over densely sampled configurations of
// the motion a -> b, each arc sampled densely too.
double sampledMotionClearance(const std::vector<Eigen::Vector3d>& pts, double radius, const ArmLengths& a,
                              const ArmLengths& b, const RobotDescription& robot) {
  double best = INFINITY;
  for (int k = 0; k <= 40; ++k) {
    const ArmPose pose = forwardKinematics(interpolateLengths(a, b, k / 40.0), robot);
    for (int j = 0; j < 3; ++j)
      for (int x = 0; x <= 40; ++x)
        best = std::min(best, bruteForce(pts, applyFrame(pose.section_base[j],
                                                         sectionPoint(pose.arcs[j], robot.sections[0].L, x / 40.0))));
  }
  return best - radius;
}

TEST_F(CloudFieldPlanTest, SameAnswersWithAndWithoutTheFieldAndCertified) {
  std::mt19937_64 rng(2024);
  int ok = 0, no_path = 0, motions = 0;
  for (int i = 0; i < 8; ++i) {
    const auto pts = sceneCloud(rng, rm());
    const double radius = 0.01;
    PlanQuery q;
    q.goal_point = rm().tip(static_cast<uint32_t>(rng() % rm().configurationCount()));
    q.options.timeout_ms = 60000;
    q.options.arm_radius = i % 3 == 0 ? 0.01 : 0.0;
    q.obstacles = {std::make_shared<PointCloud>(pts, radius)};
    uint32_t start = 0;
    do {
      start = static_cast<uint32_t>(rng() % rm().configurationCount());
    } while (planner().collides(start, q.obstacles, q.options.arm_radius));
    q.start_id = start;
    const PlanResult plain = planner().plan(q);
    for (double voxel : {i % 2 ? 0.008 : 0.02}) {
      auto cloud = std::make_shared<PointCloud>(pts, radius, fieldOptions(voxel));
      ASSERT_NE(cloud->field(), nullptr);
      PlanQuery qf = q;
      qf.obstacles = {cloud};
      const PlanResult fielded = planner().plan(qf);
      SCOPED_TRACE("query " + std::to_string(i) + " voxel " + std::to_string(voxel));
      ASSERT_EQ(fielded.status, plain.status);
      EXPECT_EQ(fielded.reason, plain.reason);
      EXPECT_EQ(fielded.cost, plain.cost);
      ASSERT_EQ(fielded.path.size(), plain.path.size());
      for (size_t w = 0; w < plain.path.size(); ++w)
        EXPECT_EQ(fielded.path.waypoints[w].id, plain.path.waypoints[w].id);
      // Both are certified lower bounds within the tolerance of the same smallest clearance; the field only
      // changes which lower bounds the searches of the cloud stop at.
      EXPECT_NEAR(fielded.stats.min_clearance, plain.stats.min_clearance, kClearanceTolerance);
      EXPECT_EQ(fielded.stats.edges_rejected, plain.stats.edges_rejected);
    }
    no_path += plain.status == PlanStatus::NoPath;
    if (plain.status != PlanStatus::Ok) continue;
    ++ok;
    for (size_t w = 0; w + 1 < plain.path.size(); ++w, ++motions) {
      const double sampled = sampledMotionClearance(pts, radius, plain.path.waypoints[w].lengths,
                                                    plain.path.waypoints[w + 1].lengths, rm().robot());
      EXPECT_GT(sampled, q.options.arm_radius) << "motion " << w;
      EXPECT_LE(plain.stats.min_clearance, sampled - q.options.arm_radius + 1e-9) << "motion " << w;
    }
  }
  EXPECT_GE(ok, 3);
  EXPECT_GE(motions, 12);
  std::printf("%d ok, %d no path, %d motions sampled\n", ok, no_path, motions);
}

}  // namespace
