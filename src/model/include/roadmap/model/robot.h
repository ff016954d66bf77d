// Robot description and discretization: the immutable inputs of a roadmap.
// Units: metres and radians. Defaults are those of docs/spec.md sections 1 and 2.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "roadmap/model/per_section.h"

namespace roadmap {

// Valid actuator region of one section: g(l1, l2) >= 0.
struct Ellipse {
  double a = -0.5766, b = 0.5789, c = -0.5766, d = 0.0, e = 0.0, f = 0.0007;
  double operator()(double l1, double l2) const {
    return a * l1 * l1 + b * l1 * l2 + c * l2 * l2 + d * l1 + e * l2 + f;
  }
};

// One section's geometry (docs/spec.md 1): its backbone, its actuators' valid region, and the
// joint that follows it (between it and the next section, or before the tip).
struct SectionGeometry {
  double L = 0.15;    // backbone length
  double r = 0.0125;  // actuator distance from the neutral axis
  Ellipse ellipse;
  double sigma = 0.0;  // joint offset along +Z after the section
  double gamma = 0.0;  // joint rotation about +Z after the section
};
bool operator==(const SectionGeometry& a, const SectionGeometry& b);

// 1 to kMaxSections sections, numbered from the base; by default three identical ones.
struct RobotDescription {
  PerSection<SectionGeometry> sections{3};
  int sectionCount() const { return sections.size(); }
};

// The actuator grid of one section (docs/spec.md 2).
struct SectionSampling {
  int samples_per_actuator = 32;
  double length_min = -0.0392;
  double length_max = 0.0392;
};
bool operator==(const SectionSampling& a, const SectionSampling& b);
// Actuator sample j of a section's grid (docs/spec.md 2); the last one is length_max exactly.
double sampleLength(const SectionSampling& s, int j);

struct Discretization {
  PerSection<SectionSampling> sections{3};  // as many as the robot's sections
  double cube_size = 0.01;
};

// Every section sampled as the first (one value per discretization field).
bool sampledAlike(const Discretization& disc);
// Three identical sections sampled alike: the arm of the product's first format, whose files and
// answers keep their form (robot_json.h, fingerprint.h).
bool isUniformThreeSection(const RobotDescription& robot, const Discretization& disc);

// Checks ranges, and that there are as many sampled sections as `sections` (1..kMaxSections);
// throws std::invalid_argument naming the field.
void validate(const Discretization& disc, int sections);

// A robot of a fleet (docs/spec.md 12.3): what one robot description file says (schema/robot.schema.json).
// The name identifies the robot in a store and in URLs; it plays no part in the roadmap's content.
struct NamedRobot {
  std::string name = "default";
  RobotDescription robot;
  Discretization disc;
};

constexpr const char* kDefaultRobotName = "default";
constexpr size_t kMaxRobotNameLength = 64;

// 1-64 characters of [a-z0-9_-], the first a letter or digit.
bool isValidRobotName(const std::string& name);
// Throws std::invalid_argument naming the name (quoted only when it is printable, never raw bytes).
void checkRobotName(const std::string& name);

}  // namespace roadmap
