// Shortest path in the cubes graph G_Q (docs/spec.md 3, 4.3): 26-neighbourhood, edge
// weights d, d sqrt2, d sqrt3. Exact A* with the admissible, consistent 3D
// octile heuristic; ties broken by a fixed order, so the path is deterministic.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "roadmap/model/cube.h"

namespace roadmap {

struct CubePath {
  std::vector<CubeKey> cubes;  // from the start cube to the goal cube, inclusive
  double length = 0;           // in cube edges (multiply by d for metres)
  uint64_t expanded = 0;       // cubes settled by the search
};

// `usable(linear index)` says whether a cube of `grid` may lie on the path.
// Returns nothing when `to` cannot be reached from `from`. `from` and `to` must be
// inside the grid and usable.
std::optional<CubePath> shortestCubePath(const CubeGrid& grid, const CubeKey& from, const CubeKey& to,
                                         const std::function<bool(uint64_t)>& usable);

// Length in cube edges of the shortest unobstructed 26-neighbour path.
double octileDistance(const CubeKey& a, const CubeKey& b);

}  // namespace roadmap
