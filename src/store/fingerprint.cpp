#include "roadmap/store/fingerprint.h"

#include <cstdio>
#include <string>

#include "format.h"
#include "hash.h"

namespace roadmap {

uint64_t fingerprint(const RobotDescription& robot, const Discretization& disc) {
  // Canonical text: every parameter printed with round-trip precision, in a fixed order.
  const Ellipse& e = robot.ellipse;
  const double values[] = {robot.L, robot.r, robot.sigma,     robot.gamma,     e.a,           e.b, e.c, e.d,
                           e.e,     e.f,     disc.length_min, disc.length_max, disc.cube_size};
  std::string text = "continuum-roadmap;format=" + std::to_string(kFormatVersion) +
                     ";samples=" + std::to_string(disc.samples_per_actuator);
  char buf[40];
  for (double v : values) {
    std::snprintf(buf, sizeof buf, ";%.17g", v);
    text += buf;
  }
  return hashBytes(text.data(), text.size());
}

std::string fingerprintHex(uint64_t fp) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fp));
  return buf;
}

}  // namespace roadmap
