#include "roadmap/model/robot.h"

#include <cmath>
#include <stdexcept>

namespace roadmap {

bool isValidRobotName(const std::string& name) {
  if (name.empty() || name.size() > kMaxRobotNameLength) return false;
  auto lowerOrDigit = [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'); };
  if (!lowerOrDigit(name[0])) return false;
  for (char c : name)
    if (!lowerOrDigit(c) && c != '_' && c != '-') return false;
  return true;
}

void checkRobotName(const std::string& name) {
  if (isValidRobotName(name)) return;
  bool printable = name.size() <= 2 * kMaxRobotNameLength;
  for (char c : name) printable = printable && c >= 0x20 && c < 0x7f && c != '"' && c != '\\';
  const std::string which =
      printable ? "robot name \"" + name + "\"" : "robot name of " + std::to_string(name.size()) + " bytes";
  throw std::invalid_argument(which +
                              " is not valid: it must be 1-64 characters of a-z, 0-9, '_' and '-', "
                              "starting with a letter or digit");
}

bool operator==(const SectionGeometry& a, const SectionGeometry& b) {
  const Ellipse &e = a.ellipse, &f = b.ellipse;
  return a.L == b.L && a.r == b.r && a.sigma == b.sigma && a.gamma == b.gamma && e.a == f.a && e.b == f.b &&
         e.c == f.c && e.d == f.d && e.e == f.e && e.f == f.f;
}

bool operator==(const SectionSampling& a, const SectionSampling& b) {
  return a.samples_per_actuator == b.samples_per_actuator && a.length_min == b.length_min &&
         a.length_max == b.length_max;
}

double sampleLength(const SectionSampling& s, int j) {
  const int n = s.samples_per_actuator;
  return j == n - 1 ? s.length_max : s.length_min + (s.length_max - s.length_min) * j / (n - 1);
}

bool sampledAlike(const Discretization& disc) {
  for (const SectionSampling& s : disc.sections)
    if (!(s == disc.sections[0])) return false;
  return true;
}

bool isUniformThreeSection(const RobotDescription& robot, const Discretization& disc) {
  if (robot.sectionCount() != 3 || disc.sections.size() != 3) return false;
  for (int i = 1; i < 3; ++i)
    if (!(robot.sections[i] == robot.sections[0]) || !(disc.sections[i] == disc.sections[0])) return false;
  return true;
}

void validate(const Discretization& disc, int sections) {
  if (sections < 1 || sections > kMaxSections)
    throw std::invalid_argument("sections: an arm has 1 to " + std::to_string(kMaxSections) + " sections, not " +
                                std::to_string(sections));
  if (disc.sections.size() != sections)
    throw std::invalid_argument("discretization: " + std::to_string(disc.sections.size()) +
                                " sampled sections for an arm of " + std::to_string(sections));
  const bool alike = sampledAlike(disc);
  for (int i = 0; i < disc.sections.size(); ++i) {
    const SectionSampling& s = disc.sections[i];
    const std::string which = alike ? "" : " of section " + std::to_string(i + 1);
    if (s.samples_per_actuator < 2 || s.samples_per_actuator > 1024)
      throw std::invalid_argument("discretization: samples per actuator" + which + " must be in [2, 1024]");
    if (!std::isfinite(s.length_min) || !std::isfinite(s.length_max) || !(s.length_min < s.length_max))
      throw std::invalid_argument("discretization: actuator range" + which + " must be finite with min < max");
  }
  if (!std::isfinite(disc.cube_size) || !(disc.cube_size >= 1e-4 && disc.cube_size <= 1.0))
    throw std::invalid_argument("discretization: cube size must be in [0.0001, 1] m");
}

}  // namespace roadmap
