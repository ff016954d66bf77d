#include "roadmap/store/fingerprint.h"

#include <cstdio>
#include <string>

#include "format.h"
#include "hash.h"

namespace roadmap {

namespace {

void appendValues(std::string& text, std::initializer_list<double> values) {
  char buf[40];
  for (double v : values) {
    std::snprintf(buf, sizeof buf, ";%.17g", v);
    text += buf;
  }
}

}  // namespace

uint64_t fingerprint(const RobotDescription& robot, const Discretization& disc) {
  // Canonical text: every parameter printed with round-trip precision, in a fixed order. Three identical
  // sections sampled alike keep the text of the first format; any other arm lists its sections.
  std::string text = "continuum-roadmap;format=" + std::to_string(kFormatVersion);
  if (isUniformThreeSection(robot, disc)) {
    const SectionGeometry& s = robot.sections[0];
    const SectionSampling& d = disc.sections[0];
    const Ellipse& e = s.ellipse;
    text += ";samples=" + std::to_string(d.samples_per_actuator);
    appendValues(
        text, {s.L, s.r, s.sigma, s.gamma, e.a, e.b, e.c, e.d, e.e, e.f, d.length_min, d.length_max, disc.cube_size});
  } else {
    text += ";sections=" + std::to_string(robot.sectionCount());
    for (int i = 0; i < robot.sectionCount(); ++i) {
      const SectionGeometry& s = robot.sections[i];
      const SectionSampling& d = disc.sections[i];
      const Ellipse& e = s.ellipse;
      text += ";section;samples=" + std::to_string(d.samples_per_actuator);
      appendValues(text, {s.L, s.r, s.sigma, s.gamma, e.a, e.b, e.c, e.d, e.e, e.f, d.length_min, d.length_max});
    }
    appendValues(text, {disc.cube_size});
  }
  return hashBytes(text.data(), text.size());
}

std::string fingerprintHex(uint64_t fp) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fp));
  return buf;
}

}  // namespace roadmap
