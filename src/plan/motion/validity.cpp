#include "roadmap/motion/validity.h"

namespace roadmap {

bool ValidityChecker::withinActuatorLimits(const ArmLengths& q) const {
  if (q.size() != robot_->sectionCount()) return false;
  for (int i = 0; i < q.size(); ++i)
    for (double v : q[i])
      if (!(v >= ranges_[i].length_min && v <= ranges_[i].length_max)) return false;
  for (int i = 0; i < q.size(); ++i)
    if (!(robot_->sections[i].ellipse(q[i][0], q[i][1]) >= 0.0)) return false;
  return true;
}

bool ValidityChecker::poseClear(const ArmPose& pose) const {
  return obstacles_->empty() || !inCollision(pose, *robot_, *obstacles_, arm_radius_);
}

bool ValidityChecker::isValid(const ArmLengths& q) const {
  return withinActuatorLimits(q) && (obstacles_->empty() || poseClear(forwardKinematics(q, *robot_)));
}

bool ValidityChecker::isMotionValid(const ArmLengths& a, const ArmLengths& b) const {
  return obstacles_->empty() || certifyMotion(a, b, *robot_, *obstacles_, arm_radius_, deadline_).clear;
}

bool ValidityChecker::isMotionValid(const ArmLengths& a, const ArmLengths& b, const PartClearances& at_a,
                                    const PartClearances& at_b) const {
  return obstacles_->empty() || certifyMotion(a, b, *robot_, *obstacles_, arm_radius_, at_a, at_b, deadline_).clear;
}

PartClearances ValidityChecker::partClearances(const ArmLengths& q) const {
  return roadmap::partClearances(q, *robot_, *obstacles_, arm_radius_, deadline_);
}

MotionClearance ValidityChecker::motionClearance(const ArmLengths& a, const ArmLengths& b) const {
  return checkMotion(a, b, *robot_, *obstacles_, arm_radius_, deadline_);
}

MotionClearance ValidityChecker::pathClearance(const std::vector<ArmLengths>& path, Deadline deadline,
                                               double tolerance) const {
  return checkPath(path, *robot_, *obstacles_, arm_radius_, deadline.min(deadline_), tolerance);
}

MotionClearance ValidityChecker::certify(const ArmLengths& a, const ArmLengths& b, const Deadline& deadline) const {
  return certifyMotion(a, b, *robot_, *obstacles_, arm_radius_, deadline);
}

MotionClearance ValidityChecker::certify(const ArmLengths& a, const ArmLengths& b, const PartClearances& at_a,
                                         const PartClearances& at_b, const Deadline& deadline) const {
  return certifyMotion(a, b, *robot_, *obstacles_, arm_radius_, at_a, at_b, deadline);
}

MotionClearance ValidityChecker::motionClearance(const ArmLengths& a, const ArmLengths& b,
                                                 const Deadline& deadline) const {
  return checkMotion(a, b, *robot_, *obstacles_, arm_radius_, deadline);
}

}  // namespace roadmap
