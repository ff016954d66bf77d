// The validity context of a query, after OMPL's StateValidityChecker and MotionValidator: the robot
// (with its calibrated ellipse), the actuator range, the obstacles and the arm radius, and the three
// questions every planner asks of them. "Valid" is docs/spec.md 10.1: inside every section's ellipse
// and the actuator range, and the backbone (grown by arm_radius) clear of every obstacle; a motion is
// the linear actuator-space motion between two configurations, certified (motion_check.h).
// Its deadline bounds every motion check it runs: past it, a motion has no verdict and is not valid.
// Holds references: the robot and the obstacles must outlive it. Immutable; thread-safe.
#pragma once

#include <vector>

#include "roadmap/collision/obstacles.h"
#include "roadmap/model/kinematics.h"
#include "roadmap/model/robot.h"
#include "roadmap/motion/motion_check.h"

namespace roadmap {

class ValidityChecker {
 public:
  // The actuator range of each section is its sampling's [length_min, length_max].
  ValidityChecker(const RobotDescription& robot, const Discretization& disc, const ObstacleList& obstacles,
                  double arm_radius, Deadline deadline = Deadline())
      : robot_(&robot),
        ranges_(disc.sections),
        obstacles_(&obstacles),
        arm_radius_(arm_radius),
        deadline_(std::move(deadline)) {}

  const RobotDescription& robot() const { return *robot_; }
  const ObstacleList& obstacles() const { return *obstacles_; }
  double armRadius() const { return arm_radius_; }
  bool hasObstacles() const { return !obstacles_->empty(); }
  const Deadline& deadline() const { return deadline_; }

  // As many sections as the robot's, every actuator length within its section's range and every section inside
  // its ellipse.
  bool withinActuatorLimits(const ArmLengths& q) const;
  // Within the actuator limits and clear of every obstacle.
  bool isValid(const ArmLengths& q) const;
  // The pose clear of every obstacle (the limits not checked: roadmap samples satisfy them).
  bool poseClear(const ArmPose& pose) const;
  // Certified verdict on the motion a -> b (certifyMotion): the cheapest form, for searches.
  bool isMotionValid(const ArmLengths& a, const ArmLengths& b) const;
  // The same with the ends' part distances held by the caller (partClearances of a and b).
  bool isMotionValid(const ArmLengths& a, const ArmLengths& b, const PartClearances& at_a,
                     const PartClearances& at_b) const;
  PartClearances partClearances(const ArmLengths& q) const;
  // Certified verdict with the smallest clearance along a -> b, and along a whole path (checkMotion, checkPath).
  MotionClearance motionClearance(const ArmLengths& a, const ArmLengths& b) const;
  // tolerance < 0: kClearanceTolerance.
  MotionClearance pathClearance(const std::vector<ArmLengths>& path, Deadline deadline = Deadline(),
                                double tolerance = -1) const;
  // certifyMotion and checkMotion under `deadline` in place of the checker's own: once the query's deadline
  // has passed, the certificates of a path already found clear (an incumbent's min_clearance).
  MotionClearance certify(const ArmLengths& a, const ArmLengths& b, const Deadline& deadline) const;
  MotionClearance certify(const ArmLengths& a, const ArmLengths& b, const PartClearances& at_a,
                          const PartClearances& at_b, const Deadline& deadline) const;
  MotionClearance motionClearance(const ArmLengths& a, const ArmLengths& b, const Deadline& deadline) const;

 private:
  const RobotDescription* robot_;
  PerSection<SectionSampling> ranges_;
  const ObstacleList* obstacles_;
  double arm_radius_;
  Deadline deadline_;
};

}  // namespace roadmap
