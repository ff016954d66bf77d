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

// A configuration as one sample ordinal per section, from the base (0 beyond the arm's sections).
struct SectionOrdinals {
  int s[kMaxSections] = {};
};

// The valid samples of one section's actuator grid, in grid order.
class SectionSamples {
 public:
  SectionSamples() = default;
  SectionSamples(const SectionGeometry& section, const SectionSampling& sampling);

  int size() const { return static_cast<int>(samples_.size()); }
  const SectionSample& operator[](int ordinal) const { return samples_[ordinal]; }
  int samplesPerActuator() const { return n_; }
  double lengthMin() const { return lo_; }
  double lengthMax() const { return hi_; }
  double lengthAt(int j) const;
  // Ordinal of grid sample (j1, j2), or -1 if outside the valid ellipse.
  int ordinalOf(int j1, int j2) const { return grid_[j1 * n_ + j2]; }
  // Nearest valid sample to (l1, l2) in actuator-length distance; ties -> lower ordinal.
  int nearest(double l1, double l2, double* distance) const;

 private:
  int n_ = 0;
  double lo_ = 0, hi_ = 0;
  std::vector<SectionSample> samples_;
  std::vector<int> grid_;
};

// Every section's samples; configuration ids are mixed-radix numbers over the sections'
// sample counts, section 1 the most significant digit.
class SampleSet {
 public:
  // Throws std::invalid_argument naming the field when the discretization does not fit the
  // robot, a section has no valid sample, or the ids do not fit 32 bits.
  SampleSet(const RobotDescription& robot, const Discretization& disc);

  int sectionCount() const { return sections_.size(); }
  const SectionSamples& section(int i) const { return sections_[i]; }

  uint64_t configurationCount() const {
    uint64_t n = 1;
    for (const SectionSamples& s : sections_) n *= static_cast<uint64_t>(s.size());
    return n;
  }
  uint32_t encode(const SectionOrdinals& o) const {
    uint32_t id = static_cast<uint32_t>(o.s[0]);
    for (int i = 1; i < sections_.size(); ++i)
      id = id * static_cast<uint32_t>(sections_[i].size()) + static_cast<uint32_t>(o.s[i]);
    return id;
  }
  SectionOrdinals decode(uint32_t id) const {
    SectionOrdinals o;
    for (int i = sections_.size() - 1; i > 0; --i) {
      const uint32_t n = static_cast<uint32_t>(sections_[i].size());
      o.s[i] = static_cast<int>(id % n);
      id /= n;
    }
    o.s[0] = static_cast<int>(id);
    return o;
  }

  ArmLengths lengths(const SectionOrdinals& o) const;
  // The arm's frames from the precomputed section transforms (no trigonometry).
  ArmPose pose(const SectionOrdinals& o) const;
  // Tip in world frame, bit-identical to forwardKinematics(lengths(o)).tip.
  Eigen::Vector3d tip(const SectionOrdinals& o) const {
    Frame f = sections_[0][o.s[0]].transform;
    const int last = sections_.size() - 1;
    for (int i = 1; i < last; ++i) f = composeFrames(f, sections_[i][o.s[i]].transform);
    return last == 0 ? f.p : applyFrame(f, sections_[last][o.s[last]].transform.p);
  }

 private:
  PerSection<SectionSamples> sections_;
};

}  // namespace roadmap
