// Robots and discretizations for tests: one value given for the whole arm, as the three-identical-section
// form of a description gives it.
#pragma once

#include "roadmap/model/robot.h"

namespace roadmap {

// Every section of `robot` (or sampled by `disc`) changed alike: what one value for the whole arm meant.
template <class F>
void eachSection(RobotDescription& robot, F&& change) {
  for (SectionGeometry& s : robot.sections) change(s);
}
inline void setSamples(Discretization& disc, int samples) {
  for (SectionSampling& s : disc.sections) s.samples_per_actuator = samples;
}
inline void setRange(Discretization& disc, double lo, double hi) {
  for (SectionSampling& s : disc.sections) s.length_min = lo, s.length_max = hi;
}

}  // namespace roadmap
