#include "roadmap/model/discretization.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace roadmap {

namespace {

int validSamples(const Discretization& disc) {
  validate(disc);  // before grid_ is sized from it
  return disc.samples_per_actuator;
}

}  // namespace

SampleSet::SampleSet(const RobotDescription& robot, const Discretization& disc)
    : n_(validSamples(disc)), lo_(disc.length_min), hi_(disc.length_max), grid_(n_ * n_, -1) {
  for (int j1 = 0; j1 < n_; ++j1) {
    for (int j2 = 0; j2 < n_; ++j2) {
      double l1 = lengthAt(j1), l2 = lengthAt(j2);
      if (!(robot.ellipse(l1, l2) >= 0.0)) continue;
      SectionSample s;
      s.j1 = j1;
      s.j2 = j2;
      s.l1 = l1;
      s.l2 = l2;
      s.arc = arcFromLengths(l1, l2, robot.r);
      s.transform = sectionTransform(s.arc, robot, 1.0, true);
      s.arc_end = sectionTransform(s.arc, robot, 1.0, false);
      grid_[j1 * n_ + j2] = static_cast<int>(samples_.size());
      samples_.push_back(s);
    }
  }
  if (samples_.empty()) throw std::invalid_argument("discretization: no actuator sample lies inside the valid ellipse");
  // encode() packs ids into 32 bits
  if (configurationCount() > std::numeric_limits<uint32_t>::max())
    throw std::invalid_argument("discretization: more than 2^32 configurations");
}

double SampleSet::lengthAt(int j) const { return lo_ + (hi_ - lo_) * j / (n_ - 1); }

int SampleSet::nearest(double l1, double l2, double* distance) const {
  int best = 0;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < size(); ++i) {
    double d1 = samples_[i].l1 - l1, d2 = samples_[i].l2 - l2;
    double d3 = d1 + d2;  // change of l3 = -(l1 + l2)
    double d = d1 * d1 + d2 * d2 + d3 * d3;
    if (d < best_d2) {
      best_d2 = d;
      best = i;
    }
  }
  if (distance) *distance = std::sqrt(best_d2);
  return best;
}

ArmLengths SampleSet::lengths(const SectionOrdinals& o) const {
  ArmLengths out;
  for (int i = 0; i < kSections; ++i) out[i] = {samples_[o.s[i]].l1, samples_[o.s[i]].l2};
  return out;
}

}  // namespace roadmap

namespace roadmap {
ArmPose SampleSet::pose(const SectionOrdinals& o) const {
  ArmPose pose;
  Frame base;
  for (int i = 0; i < kSections; ++i) {
    const SectionSample& s = samples_[o.s[i]];
    pose.arcs[i] = s.arc;
    pose.section_base[i] = base;
    pose.section_end[i] = i == 0 ? s.arc_end : composeFrames(base, s.arc_end);
    base = i == 0 ? s.transform : composeFrames(base, s.transform);
  }
  pose.tip = base.p;
  return pose;
}
}  // namespace roadmap
