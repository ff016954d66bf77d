// The robot description and discretization as JSON (catalog rows, --robot files, answers).
#pragma once

#include <nlohmann/json.hpp>

#include "roadmap/model/robot.h"

namespace roadmap {

// Parses a robot description in either form (docs/spec.md 12.3): three identical sections given by
// top-level fields, or "sections": [...] from the base. Missing keys keep their defaults, unknown keys
// and non-finite or out-of-range values are errors. Throws std::invalid_argument
// naming the field.
RobotDescription robotFromJson(const nlohmann::json& j);
nlohmann::json robotToJson(const RobotDescription& robot);
nlohmann::json discretizationToJson(const Discretization& disc);
// The "discretization" object of a description for an arm of `sections` sections; what it leaves
// out is taken from `fallback` (its last section's sampling for sections beyond its own).
Discretization discretizationFromJson(const nlohmann::json& j, int sections, const Discretization& fallback);

// A robot description file (schema/robot.schema.json): the fields of robotFromJson plus an optional "name"
// and an optional "discretization" object; what it leaves out is taken from `fallback`. Validates the name
// and the discretization; throws std::invalid_argument naming the field.
NamedRobot namedRobotFromJson(const nlohmann::json& j, const NamedRobot& fallback);
// Canonical form: every field present; the top-level form for three identical sections, "sections"
// otherwise; a discretization field a scalar when every section has the same value.
nlohmann::json namedRobotToJson(const NamedRobot& robot);

}  // namespace roadmap
