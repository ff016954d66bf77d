#include "roadmap/model/discretization.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace roadmap {

SectionSamples::SectionSamples(const SectionGeometry& section, const SectionSampling& sampling)
    : n_(sampling.samples_per_actuator),
      lo_(sampling.length_min),
      hi_(sampling.length_max),
      grid_(static_cast<size_t>(n_) * n_, -1) {
  for (int j1 = 0; j1 < n_; ++j1) {
    for (int j2 = 0; j2 < n_; ++j2) {
      double l1 = lengthAt(j1), l2 = lengthAt(j2);
      if (!(section.ellipse(l1, l2) >= 0.0)) continue;
      SectionSample s;
      s.j1 = j1;
      s.j2 = j2;
      s.l1 = l1;
      s.l2 = l2;
      s.arc = arcFromLengths(l1, l2, section.r);
      s.transform = sectionTransform(s.arc, section, 1.0, true);
      s.arc_end = sectionTransform(s.arc, section, 1.0, false);
      grid_[j1 * n_ + j2] = static_cast<int>(samples_.size());
      samples_.push_back(s);
    }
  }
}

double SectionSamples::lengthAt(int j) const { return sampleLength({n_, lo_, hi_}, j); }

int SectionSamples::nearest(double l1, double l2, double* distance) const {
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

SampleSet::SampleSet(const RobotDescription& robot, const Discretization& disc) {
  validate(disc, robot.sectionCount());  // before any grid is sized from it
  for (int i = 0; i < robot.sectionCount(); ++i) {
    sections_.push_back(SectionSamples(robot.sections[i], disc.sections[i]));
    if (sections_.back().size() == 0)
      throw std::invalid_argument("discretization: no actuator sample" +
                                  (robot.sectionCount() == 1 ? std::string() : " of section " + std::to_string(i + 1)) +
                                  " lies inside the valid ellipse");
  }
  // encode() packs ids into 32 bits
  if (configurationCount() > std::numeric_limits<uint32_t>::max())
    throw std::invalid_argument("discretization: " + std::to_string(configurationCount()) +
                                " configurations, more than the 2^32 an id can number");
}

ArmLengths SampleSet::lengths(const SectionOrdinals& o) const {
  ArmLengths out(sections_.size());
  for (int i = 0; i < sections_.size(); ++i) out[i] = {sections_[i][o.s[i]].l1, sections_[i][o.s[i]].l2};
  return out;
}

ArmPose SampleSet::pose(const SectionOrdinals& o) const {
  ArmPose pose;
  const int n = sections_.size();
  pose.arcs = PerSection<ArcParams>(n);
  pose.section_base = pose.section_end = PerSection<Frame>(n);
  Frame base;
  for (int i = 0; i < n; ++i) {
    const SectionSample& s = sections_[i][o.s[i]];
    pose.arcs[i] = s.arc;
    pose.section_base[i] = base;
    pose.section_end[i] = i == 0 ? s.arc_end : composeFrames(base, s.arc_end);
    base = i == 0 ? s.transform : composeFrames(base, s.transform);
  }
  pose.tip = base.p;
  return pose;
}

}  // namespace roadmap
