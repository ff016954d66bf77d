// The obstacle set of Table 1 with each sphere replaced by another kind: a box and a
// capsule of the sphere's volume in a seeded random orientation, or a cloud of points on its
// surface. Deterministic for a seed and case index.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "cases.h"
#include "roadmap/collision/distance_field.h"

namespace roadmap::bench {

enum class ObstacleKind { Sphere, Box, Capsule, Points };
ObstacleKind parseObstacleKind(const std::string& name);  // throws std::invalid_argument
const char* kindName(ObstacleKind kind);

struct CaseObstacles {
  ObstacleList list;    // for the planner in process
  nlohmann::json json;  // the same obstacles as a request's "obstacles" array
  size_t points = 0;    // cloud points in all
  std::string scene;    // over HTTP: an uploaded scene the requests name instead of `json`
};

// cloud_points 0: 2,000 points per sphere, each point's radius the sampling spacing;
// otherwise one cloud of that many points over all spheres, spaced evenly by area.
// Clouds build their distance field with `field` (an empty region: none).
CaseObstacles caseObstacles(const BenchCase& c, ObstacleKind kind, size_t cloud_points, uint64_t seed, size_t index,
                            const DistanceFieldOptions& field = {});

}  // namespace roadmap::bench
