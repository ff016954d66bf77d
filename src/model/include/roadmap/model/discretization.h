// The discretized section samples (docs/spec.md 2) and configuration ids.
// Immutable after construction; thread-safe.
#pragma once

#include <cstdint>
#include <vector>

#include "roadmap/model/kinematics.h"
#include "roadmap/model/robot.h"

namespace roadmap {

struct SectionSample {
  int j1 = 0, j2 = 0;     // actuator grid indices, 0 = most negative length
  double l1 = 0, l2 = 0;  // actuator length changes; l3 = -(l1 + l2)
  ArcParams arc;
  Frame transform;  // T_i(1) including the joint, in the section's base frame
  Frame arc_end;    // T_i(1) without the joint
};

struct SectionOrdinals {
  int s[kSections];
};

class SampleSet {
 public:
  SampleSet(const RobotDescription& robot, const Discretization& disc);

  int size() const { return static_cast<int>(samples_.size()); }
  const SectionSample& operator[](int ordinal) const { return samples_[ordinal]; }
  int samplesPerActuator() const { return n_; }
  double lengthAt(int j) const;
  // Ordinal of grid sample (j1, j2), or -1 if outside the valid ellipse.
  int ordinalOf(int j1, int j2) const { return grid_[j1 * n_ + j2]; }

  // Nearest valid sample to (l1, l2) in actuator-length distance; ties -> lower ordinal.
  int nearest(double l1, double l2, double* distance) const;

  uint64_t configurationCount() const {
    uint64_t n = samples_.size();
    return n * n * n;
  }
  uint32_t encode(const SectionOrdinals& o) const {
    uint32_t n = static_cast<uint32_t>(samples_.size());
    return (static_cast<uint32_t>(o.s[0]) * n + static_cast<uint32_t>(o.s[1])) * n + static_cast<uint32_t>(o.s[2]);
  }
  SectionOrdinals decode(uint32_t id) const {
    uint32_t n = static_cast<uint32_t>(samples_.size());
    SectionOrdinals o;
    o.s[2] = static_cast<int>(id % n);
    id /= n;
    o.s[1] = static_cast<int>(id % n);
    o.s[0] = static_cast<int>(id / n);
    return o;
  }

  ArmLengths lengths(const SectionOrdinals& o) const;
  // The arm's frames from the precomputed section transforms (no trigonometry).
  ArmPose pose(const SectionOrdinals& o) const;
  // Tip in world frame, bit-identical to forwardKinematics(lengths(o)).tip.
  Eigen::Vector3d tip(const SectionOrdinals& o) const {
    Frame f12 = composeFrames(samples_[o.s[0]].transform, samples_[o.s[1]].transform);
    return applyFrame(f12, samples_[o.s[2]].transform.p);
  }

 private:
  int n_;
  double lo_, hi_;
  std::vector<SectionSample> samples_;
  std::vector<int> grid_;
};

}  // namespace roadmap
