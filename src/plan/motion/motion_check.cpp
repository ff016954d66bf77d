#include "roadmap/motion/motion_check.h"

#include <algorithm>
#include <limits>
#include <queue>

namespace roadmap {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kParts = 2 * kMaxSections;  // arc j at 2j, joint segment j at 2j + 1; +inf beyond the arm
// Rounding of the kinematics and of the distances (the straight-arc branch is exact to 2e-9 m).
constexpr double kDistanceSlack = 1e-8;
// Below this many metres of possible displacement an interval is not split further: undecided.
constexpr double kSmallestDisplacement = 1e-9;
// Bounds the work on a motion that grazes an obstacle: beyond it the motion is not certified.
constexpr uint64_t kMaxSplits = 100000;

using PartDistances = PartClearances;

// Obstacles between two looks at the deadline: a look costs a clock read, an obstacle at least a few.
constexpr size_t kObstaclesPerDeadlineCheck = 8;

// Whether the pose touches an obstacle whose verdict is much cheaper than its distances (a point cloud):
// a refused motion's sample then costs one verdict instead of every part's exact distance.
bool touchesCheaply(const ArmPose& pose, const RobotDescription& robot, const ObstacleList& obstacles,
                    double arm_radius, uint64_t& evaluations) {
  for (const auto& ob : obstacles) {
    if (!ob->verdictCheaperThanDistance()) continue;
    for (int j = 0; j < robot.sectionCount(); ++j) {
      ++evaluations;
      if (sectionInCollision(*ob, pose.section_base[j], pose.arcs[j], pose.section_end[j], robot.sections[j],
                             arm_radius))
        return true;
    }
  }
  return false;
}

// Smallest distance of every obstacle to each part of the arm in configuration q (+inf for absent parts).
// Past the deadline: -inf everywhere (no verdict), and *timed_out set. With `contact`: when the verdicts of
// touchesCheaply find the pose touching, *contact is set and the distances are not computed.
PartDistances partDistances(const ArmLengths& q, const RobotDescription& robot, const ObstacleList& obstacles,
                            double arm_radius, const DistancePrecision& precision, uint64_t& evaluations,
                            const Deadline& deadline, bool* timed_out, bool* contact = nullptr) {
  PartDistances d;
  d.fill(kInf);
  ArmPose pose = forwardKinematics(q, robot);
  if (contact && touchesCheaply(pose, robot, obstacles, arm_radius, evaluations)) {
    *contact = true;
    return d;
  }
  for (size_t k = 0; k < obstacles.size(); ++k) {
    if (k % kObstaclesPerDeadlineCheck == 0 && deadline.expired()) {
      d.fill(-kInf);
      *timed_out = true;
      return d;
    }
    const auto& ob = obstacles[k];
    for (int j = 0; j < robot.sectionCount(); ++j) {
      const SectionGeometry& section = robot.sections[j];
      d[2 * j] =
          std::min(d[2 * j], ob->arcDistanceLowerBound(pose.section_base[j], pose.arcs[j], section.L, precision));
      ++evaluations;
      if (section.sigma > 0) {
        const Frame& end = pose.section_end[j];
        d[2 * j + 1] = std::min(d[2 * j + 1],
                                ob->segmentDistanceLowerBound(end.p, end.p + section.sigma * end.R.col(2), precision));
        ++evaluations;
      }
    }
  }
  return d;
}

double smallest(const PartDistances& d) { return *std::min_element(d.begin(), d.end()); }

struct Interval {
  double s0, s1;
  PartDistances d0, d1;
  double bound;  // lower bound of the smallest distance minus arm_radius on [s0, s1]
};
struct HigherBound {
  bool operator()(const Interval& x, const Interval& y) const {
    return x.bound > y.bound || (x.bound == y.bound && x.s0 > y.s0);
  }
};

// What a search computes: a verdict (its distances lower bounds within kVerdictPrecision) or a clearance
// figure (the same, and never coarser than a quarter of the tolerance: the rest is the bisection's).
enum class Sharpness { Verdict, Figure };

DistancePrecision verdictPrecision(double arm_radius) {
  return {kVerdictPrecision.absolute, kVerdictPrecision.relative, arm_radius};
}

class MotionSearch {
 public:
  MotionSearch(const ArmLengths& a, const ArmLengths& b, const RobotDescription& robot, const ObstacleList& obstacles,
               double arm_radius, const Deadline& deadline, Sharpness sharpness)
      : a_(a),
        b_(b),
        robot_(robot),
        obstacles_(obstacles),
        arm_radius_(arm_radius),
        deadline_(deadline),
        sharpness_(sharpness) {
    MotionSpeedBound speed = motionSpeedBound(a, b, robot);
    for (int j = 0; j < robot.sectionCount(); ++j) {
      speed_[2 * j] = speed.arc[j];
      speed_[2 * j + 1] = speed.joint[j];
    }
    max_speed_ = *std::max_element(speed_.begin(), speed_.end());
  }

  // Branch and bound on [0, 1]. Stops when the interval of lowest bound is certified (bound > 0) and
  // that bound is within tolerance of min(cap, smallest sampled clearance).
  // at_a, at_b: the ends' part distances when the caller holds them (partClearances), else computed here.
  MotionClearance run(double cap, double tolerance, const PartDistances* at_a = nullptr,
                      const PartDistances* at_b = nullptr) {
    MotionClearance out;
    precision_ = verdictPrecision(arm_radius_);
    if (sharpness_ == Sharpness::Figure) {  // as sharp as a verdict near contact, within a quarter of it beyond
      precision_.largest = 0.25 * tolerance;
      precision_.absolute = std::min(precision_.absolute, precision_.largest);
      tolerance -= precision_.largest;
    }
    PartDistances d0 = at_a ? *at_a : distancesAt(0.0, out), d1 = at_b ? *at_b : distancesAt(1.0, out);
    if (out.timed_out) return collided(out);
    upper_ = std::min(smallest(d0), smallest(d1)) - arm_radius_;
    if (upper_ < 0) return collided(out);
    // The cheap certificate (docs/motion.md): ends clear by more than any point can move, no sample needed.
    const Interval whole = interval(0.0, 1.0, d0, d1);
    if (whole.bound > 0 && cap <= 0) {
      out.min_clearance = whole.bound;
      return out;
    }
    std::priority_queue<Interval, std::vector<Interval>, HigherBound> open;
    open.push(whole);
    for (uint64_t splits = 0;; ++splits) {
      Interval top = open.top();
      bool undecidable = max_speed_ * (top.s1 - top.s0) < kSmallestDisplacement || splits >= kMaxSplits;
      if (top.bound > 0 && (undecidable || top.bound >= std::min(cap, upper_) - tolerance)) {
        out.min_clearance = top.bound;
        return out;
      }
      if (undecidable) {
        out.clear = false;
        out.min_clearance = std::min(top.bound, 0.0);
        return out;
      }
      open.pop();
      double mid = 0.5 * (top.s0 + top.s1);
      bool contact = false;
      PartDistances dm = distancesAt(mid, out, &contact);
      if (contact) {  // a sample touches: not clear, whatever its exact clearance (below 0)
        upper_ = std::min(upper_, 0.0);
        return collided(out);
      }
      if (out.timed_out) return collided(out);
      upper_ = std::min(upper_, smallest(dm) - arm_radius_);
      if (upper_ < 0) return collided(out);
      open.push(interval(top.s0, mid, top.d0, dm));
      open.push(interval(mid, top.s1, dm, top.d1));
    }
  }

  double sampledClearance() const { return upper_; }

 private:
  PartDistances distancesAt(double s, MotionClearance& out, bool* contact = nullptr) const {
    return partDistances(interpolateLengths(a_, b_, s), robot_, obstacles_, arm_radius_, precision_, out.evaluations,
                         deadline_, &out.timed_out, contact);
  }

  // A part's distance is speed-Lipschitz in s, so on [s0, s1] it is at least (d0 + d1 - speed (s1 - s0)) / 2.
  Interval interval(double s0, double s1, const PartDistances& d0, const PartDistances& d1) const {
    Interval iv{s0, s1, d0, d1, kInf};
    for (int k = 0; k < kParts; ++k) {
      if (d0[k] == kInf) continue;
      double lower = std::min({0.5 * (d0[k] + d1[k] - speed_[k] * (s1 - s0)), d0[k], d1[k]});
      iv.bound = std::min(iv.bound, lower - arm_radius_ - kDistanceSlack);
    }
    return iv;
  }

  MotionClearance collided(MotionClearance out) const {
    out.clear = false;
    out.min_clearance = out.timed_out ? -kInf : upper_;
    return out;
  }

  const ArmLengths& a_;
  const ArmLengths& b_;
  const RobotDescription& robot_;
  const ObstacleList& obstacles_;
  double arm_radius_;
  const Deadline& deadline_;
  Sharpness sharpness_;
  DistancePrecision precision_;
  std::array<double, kParts> speed_{};
  double max_speed_ = 0;
  double upper_ = kInf;
};

}  // namespace

ArmLengths interpolateLengths(const ArmLengths& a, const ArmLengths& b, double s) {
  ArmLengths q(a.size());
  for (int j = 0; j < a.size(); ++j)
    for (int k = 0; k < 2; ++k) q[j][k] = s == 1.0 ? b[j][k] : a[j][k] + s * (b[j][k] - a[j][k]);
  return q;
}

MotionSpeedBound motionSpeedBound(const ArmLengths& a, const ArmLengths& b, const RobotDescription& robot) {
  MotionSpeedBound bound;
  double turned = 0;  // A_j: bound of the turning rate of the frame at section j's base
  double moved = 0;   // B_j: bound of the speed of section j's base point
  for (int j = 0; j < robot.sectionCount(); ++j) {
    const SectionGeometry& section = robot.sections[j];
    double d1 = b[j][0] - a[j][0], d2 = b[j][1] - a[j][1];
    double w = 2.0 / (std::sqrt(3.0) * section.r) * std::sqrt(std::max(0.0, d1 * d1 - d1 * d2 + d2 * d2));
    bound.arc[j] = moved + section.L * turned + 0.5 * section.L * w;
    turned += w;
    bound.joint[j] = bound.arc[j] + section.sigma * turned;
    moved = bound.joint[j];
  }
  // Relative rounding margin: the constants bound speeds; distances are compared with them.
  for (int j = 0; j < robot.sectionCount(); ++j) {
    bound.arc[j] *= 1.0 + 1e-12;
    bound.joint[j] *= 1.0 + 1e-12;
  }
  return bound;
}

MotionClearance checkMotion(const ArmLengths& a, const ArmLengths& b, const RobotDescription& robot,
                            const ObstacleList& obstacles, double arm_radius, const Deadline& deadline) {
  if (obstacles.empty()) return {};
  return MotionSearch(a, b, robot, obstacles, arm_radius, deadline, Sharpness::Figure).run(kInf, kClearanceTolerance);
}

MotionClearance certifyMotion(const ArmLengths& a, const ArmLengths& b, const RobotDescription& robot,
                              const ObstacleList& obstacles, double arm_radius, const Deadline& deadline) {
  if (obstacles.empty()) return {};
  return MotionSearch(a, b, robot, obstacles, arm_radius, deadline, Sharpness::Verdict).run(0.0, kClearanceTolerance);
}

PartClearances partClearances(const ArmLengths& q, const RobotDescription& robot, const ObstacleList& obstacles,
                              double arm_radius, const Deadline& deadline) {
  uint64_t evaluations = 0;
  bool timed_out = false;
  return partDistances(q, robot, obstacles, 0.0, verdictPrecision(arm_radius), evaluations, deadline, &timed_out);
}

MotionClearance certifyMotion(const ArmLengths& a, const ArmLengths& b, const RobotDescription& robot,
                              const ObstacleList& obstacles, double arm_radius, const PartClearances& at_a,
                              const PartClearances& at_b, const Deadline& deadline) {
  if (obstacles.empty()) return {};
  return MotionSearch(a, b, robot, obstacles, arm_radius, deadline, Sharpness::Verdict)
      .run(0.0, kClearanceTolerance, &at_a, &at_b);
}

MotionClearance checkPath(const std::vector<ArmLengths>& path, const RobotDescription& robot,
                          const ObstacleList& obstacles, double arm_radius, Deadline deadline, double tolerance) {
  if (!(tolerance >= 0)) tolerance = kClearanceTolerance;
  MotionClearance total;
  if (obstacles.empty() || path.empty()) return total;
  if (path.size() == 1)
    return MotionSearch(path[0], path[0], robot, obstacles, arm_radius, deadline, Sharpness::Figure)
        .run(INFINITY, tolerance);
  // First certify every motion; then sharpen only the motions whose bound may hold the path's minimum.
  std::vector<MotionClearance> first(path.size() - 1);
  double sampled = kInf;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    if (deadline.expired()) {  // the rest unchecked: no verdict
      total.clear = false;
      total.timed_out = true;
      return total;
    }
    MotionSearch search(path[i], path[i + 1], robot, obstacles, arm_radius, deadline, Sharpness::Figure);
    first[i] = search.run(0.0, tolerance);
    total.evaluations += first[i].evaluations;
    if (first[i].timed_out) {
      total.clear = false;
      total.timed_out = true;
      return total;
    }
    sampled = std::min(sampled, search.sampledClearance());
    if (!first[i].clear) {
      total.clear = false;
      total.min_clearance = first[i].min_clearance;
      return total;
    }
  }
  total.min_clearance = sampled;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    MotionClearance c = first[i];
    if (c.min_clearance < sampled - tolerance && !deadline.expired()) {  // else a lower bound only
      // The sharpening stops at the deadline too; the first pass's certified bound then stands.
      const MotionClearance sharp =
          MotionSearch(path[i], path[i + 1], robot, obstacles, arm_radius, deadline, Sharpness::Figure)
              .run(sampled, tolerance);
      total.evaluations += sharp.evaluations;
      if (!sharp.timed_out && sharp.clear) c = sharp;
    }
    total.min_clearance = std::min(total.min_clearance, c.min_clearance);
  }
  return total;
}

}  // namespace roadmap
