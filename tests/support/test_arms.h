// Arms of 1 to 5 sections for tests, each section with its own geometry and sampling, small enough for
// brute force: every section differs from the others in L, r, sigma, gamma and its actuator range.
#pragma once

#include "roadmap/model/robot.h"

namespace roadmap::testing {

struct TestArm {
  RobotDescription robot;
  Discretization disc;
};

// Section i of an arm: lengths shrink towards the tip; the ellipse and range scale with r as the default
// section's do (docs/spec.md 1), so every section bends up to about pi.
inline SectionGeometry testSection(int i) {
  SectionGeometry s;
  s.L = 0.17 - 0.02 * i;
  s.r = 0.0135 - 0.0008 * i;
  const double k = s.r / 0.0125;
  s.ellipse.f *= k * k;
  s.sigma = i % 2 == 0 ? 0.004 : 0.0;
  s.gamma = i == 1 ? 0.3 : 0.0;
  return s;
}

// An arm of n sections with `samples` samples per actuator in every section but the base one (one more).
inline TestArm testArm(int n, int samples, double cube = 0.05) {
  TestArm arm;
  arm.robot.sections = PerSection<SectionGeometry>();
  arm.disc.sections = PerSection<SectionSampling>();
  for (int i = 0; i < n; ++i) {
    const SectionGeometry s = testSection(i);
    arm.robot.sections.push_back(s);
    SectionSampling d;
    d.samples_per_actuator = i == 0 ? samples + 1 : samples;
    d.length_max = 0.0392 * s.r / 0.0125;
    d.length_min = -d.length_max;
    arm.disc.sections.push_back(d);
  }
  arm.disc.cube_size = cube;
  return arm;
}

}  // namespace roadmap::testing
