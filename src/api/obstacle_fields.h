// Request readers for each obstacle kind (docs/http.md, schema/http/common.json#/$defs/obstacle).
// Every error names the field, as "obstacles[2].half_extents[1] must be positive".
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "roadmap/obstacles.h"

namespace roadmap {

// What one request may still spend on point clouds.
struct ObstacleBudget {
  size_t points_left = 0;
  size_t max_points = 0;
};

std::shared_ptr<const Obstacle> parseSphereObstacle(const nlohmann::json& o, const std::string& path, ObstacleBudget&);
std::shared_ptr<const Obstacle> parseBoxObstacle(const nlohmann::json& o, const std::string& path, ObstacleBudget&);
std::shared_ptr<const Obstacle> parseCapsuleObstacle(const nlohmann::json& o, const std::string& path, ObstacleBudget&);
// An empty point list is valid and yields nullptr (nothing to avoid).
std::shared_ptr<const Obstacle> parsePointsObstacle(const nlohmann::json& o, const std::string& path, ObstacleBudget&);

}  // namespace roadmap
