// The robot description and discretization as JSON (catalog rows, --robot files, answers).
#pragma once

#include <nlohmann/json.hpp>

#include "roadmap/model/robot.h"

namespace roadmap {

// Parses a robot description; missing keys keep their defaults, unknown keys
// and non-finite or out-of-range values are errors. Throws std::invalid_argument
// naming the field.
RobotDescription robotFromJson(const nlohmann::json& j);
nlohmann::json robotToJson(const RobotDescription& robot);
nlohmann::json discretizationToJson(const Discretization& disc);

// A robot description file (schema/robot.schema.json): the fields of robotFromJson plus an optional "name"
// and an optional "discretization" object; what it leaves out is taken from `fallback`. Validates the name
// and the discretization; throws std::invalid_argument naming the field.
NamedRobot namedRobotFromJson(const nlohmann::json& j, const NamedRobot& fallback);
// Canonical form: every field present.
nlohmann::json namedRobotToJson(const NamedRobot& robot);

}  // namespace roadmap
