// Certified collision check of a motion (docs/spec.md 10.1): the 2n actuator variables move linearly
// from a to b, q(s) = a + s (b - a), s in [0, 1]. Pure functions; thread-safe.
//
// The bound (derivation in docs/motion.md). Per section j, the bending vector
// w_j = (phi cos theta, phi sin theta) = ((2 l1 - l2) / (sqrt3 r), l2 / r) is linear in the lengths, so along
// the motion it moves at the constant rate
//   W_j = |w_j(b) - w_j(a)| = 2 / (sqrt3 r) * sqrt(dl1^2 - dl1 dl2 + dl2^2)   (per unit s),
// with no singularity at the straight section. The section's frame at arc fraction xi is exp(xi [w_j^perp; L e_z]),
// whose rotation turns, per unit s, by at most xi W_j (the exponential map's Jacobian has norm <= 1). Hence
// the tangent at a point beyond sections 1..j-1 and a fraction xi of section j turns at most
// A_j + xi W_j, A_j = W_1 + ... + W_{j-1}, and a point (integral of the tangent over arc length) moves at most
//   arc j, any point:            B_j + L A_j + L W_j / 2
//   joint segment j, any point:  B_j + L A_j + L W_j / 2 + sigma (A_j + W_j)  =: B_{j+1},   B_1 = 0
// per unit s. Obstacle distances to a part are therefore Lipschitz in s with that constant, and an
// interval [s0, s1] whose ends have distances d0, d1 is clear when (d0 + d1 - C (s1 - s0)) / 2 > arm_radius.
// The check subdivides (branch and bound on that lower bound) until every interval is certified, a
// sampled configuration collides, or the interval is too small to decide (then: not clear).
//
// Precondition on obstacles: a positive distanceToArc / distanceToSegment is a lower bound of the Euclidean
// distance between the obstacle and the part (true of every exact distance).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "roadmap/collision/obstacles.h"
#include "roadmap/core/deadline.h"
#include "roadmap/model/kinematics.h"
#include "roadmap/model/robot.h"

namespace roadmap {

struct MotionClearance {
  bool clear = true;  // certified: every configuration on the segment is clear
  double min_clearance =
      INFINITY;  // lower bound of the smallest obstacle distance minus arm_radius along the segment (metres)
  uint64_t evaluations = 0;  // distance evaluations spent
  bool timed_out = false;    // the deadline passed before the verdict: clear false, min_clearance -inf
};

// Certified check of the linear actuator-space motion a -> b. Conservative: `clear` is never true for a motion
// that touches an obstacle under arbitrarily dense sampling. When clear, min_clearance is within
// kClearanceTolerance of the true smallest clearance; when not clear it is <= 0 (a lower bound only).
// Every check stops once `deadline` passes (looking at it every few obstacles): timed_out, not clear.
MotionClearance checkMotion(const ArmLengths& a, const ArmLengths& b, const RobotDescription& robot,
                            const ObstacleList& obstacles, double arm_radius, const Deadline& deadline = Deadline());
// The same for a whole path (consecutive pairs); min_clearance is the smallest over the path. Past the
// deadline, before every motion is certified: timed_out (and clear false); after, min_clearance may stay a
// lower bound coarser than the tolerance (kClearanceTolerance unless given).
MotionClearance checkPath(const std::vector<ArmLengths>& path, const RobotDescription& robot,
                          const ObstacleList& obstacles, double arm_radius, Deadline deadline = Deadline(),
                          double tolerance = -1);

// Only the verdict: stops at the first certificate (min_clearance then only a positive lower bound). The
// cheapest form, for planners that check many candidate motions.
MotionClearance certifyMotion(const ArmLengths& a, const ArmLengths& b, const RobotDescription& robot,
                              const ObstacleList& obstacles, double arm_radius, const Deadline& deadline = Deadline());

// A lower bound of the smallest obstacle distance (not minus arm_radius) to each part of the arm in
// configuration q, within kVerdictPrecision (arm_radius its floor): arc j at 2 j, the joint segment after it at
// 2 j + 1 (+inf when sigma = 0 or without obstacles). What a motion check evaluates at the ends of a motion; a
// search that checks many motions sharing an end computes it once. Entries beyond the arm's 2n parts are +inf.
using PartClearances = std::array<double, 2 * kMaxSections>;
// Past the deadline: -inf for every part (no verdict).
PartClearances partClearances(const ArmLengths& q, const RobotDescription& robot, const ObstacleList& obstacles,
                              double arm_radius, const Deadline& deadline = Deadline());
// certifyMotion with the ends' part distances given (partClearances(a), partClearances(b) for the same robot
// and obstacles): the same verdict and min_clearance, and evaluations without the ends'.
MotionClearance certifyMotion(const ArmLengths& a, const ArmLengths& b, const RobotDescription& robot,
                              const ObstacleList& obstacles, double arm_radius, const PartClearances& at_a,
                              const PartClearances& at_b, const Deadline& deadline = Deadline());

// Accuracy of a reported min_clearance (metres).
constexpr double kClearanceTolerance = 1e-3;
// How sharp the distances of a verdict are (DistancePrecision without its floor): within 1e-5 m, or a quarter
// of the margin above arm_radius. A certificate needs lower bounds only; a motion that keeps clear by more than
// about 1.3e-5 m is still certified.
constexpr DistancePrecision kVerdictPrecision{1e-5, 0.25, 0.0};

// Per unit s, an upper bound of the speed of any point of each section's arc and of the joint segment
// after it, for the motion a -> b (the constants above).
struct MotionSpeedBound {
  std::array<double, kMaxSections> arc{}, joint{};  // 0 beyond the arm's sections
};
MotionSpeedBound motionSpeedBound(const ArmLengths& a, const ArmLengths& b, const RobotDescription& robot);

// a + s (b - a), every length.
ArmLengths interpolateLengths(const ArmLengths& a, const ArmLengths& b, double s);

}  // namespace roadmap
