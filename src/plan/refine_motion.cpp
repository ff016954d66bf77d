#include "roadmap/motion_check.h"
#include "roadmap/refine.h"

namespace roadmap {

MotionCheck certifiedMotionCheck(const RobotDescription& robot, const ObstacleList& obstacles, double arm_radius) {
  return [&robot, &obstacles, arm_radius](const ArmLengths& a, const ArmLengths& b) {
    return certifyMotion(a, b, robot, obstacles, arm_radius).clear;
  };
}

}  // namespace roadmap
