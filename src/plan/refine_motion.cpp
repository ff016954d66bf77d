#include "roadmap/refine.h"

namespace roadmap {

// TEMPORARY until branch `motion` lands: dense sampling, not certified.
MotionCheck certifiedMotionCheck(const RobotDescription& robot, const ObstacleList& obstacles, double arm_radius) {
  return [&robot, &obstacles, arm_radius](const ArmLengths& a, const ArmLengths& b) {
    for (int k = 0; k <= 64; ++k) {
      double t = k / 64.0;
      ArmLengths l;
      for (int i = 0; i < kSections; ++i)
        for (int j = 0; j < 2; ++j) l[i][j] = a[i][j] + t * (b[i][j] - a[i][j]);
      if (inCollision(forwardKinematics(l, robot), robot, obstacles, arm_radius)) return false;
    }
    return true;
  };
}

}  // namespace roadmap
