// The fingerprint of what a roadmap was built for (schema/roadmap_format.md, "Fingerprint").
#pragma once

#include <cstdint>
#include <string>

#include "roadmap/model/robot.h"

namespace roadmap {

// 64-bit fingerprint of robot + discretization + on-disk format version.
// Every shard header carries it; a mismatch means "not built for this model".
uint64_t fingerprint(const RobotDescription& robot, const Discretization& disc);
std::string fingerprintHex(uint64_t fp);

}  // namespace roadmap
