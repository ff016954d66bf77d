#include "roadmap/search/cube_path.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <queue>
#include <unordered_map>

namespace roadmap {

double octileDistance(const CubeKey& a, const CubeKey& b) {
  int d[3] = {std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)};
  std::sort(d, d + 3);  // d[0] <= d[1] <= d[2]
  return d[0] * std::sqrt(3.0) + (d[1] - d[0]) * std::sqrt(2.0) + (d[2] - d[1]);
}

namespace {
struct Entry {
  double f, g;
  uint64_t index;
  // Smallest f first; then the deeper entry (closer to the goal); then the lower index.
  bool operator<(const Entry& o) const {
    if (f != o.f) return f > o.f;
    if (g != o.g) return g < o.g;
    return index > o.index;
  }
};
struct NodeState {
  double g = std::numeric_limits<double>::infinity();
  uint64_t parent = std::numeric_limits<uint64_t>::max();
  bool closed = false;
};
}  // namespace

std::optional<CubePath> shortestCubePath(const CubeGrid& grid, const CubeKey& from, const CubeKey& to,
                                         const std::function<bool(uint64_t)>& usable) {
  static const double kStep[4] = {0.0, 1.0, std::sqrt(2.0), std::sqrt(3.0)};
  // The search usually settles a thin region around the straight line: a hash map
  // keeps a query's memory proportional to that, not to the grid.
  std::unordered_map<uint64_t, NodeState> state;
  state.reserve(4096);
  std::priority_queue<Entry> open;
  const uint64_t start = grid.index(from), goal = grid.index(to);
  state[start].g = 0;
  open.push({octileDistance(from, to), 0.0, start});
  CubePath path;
  while (!open.empty()) {
    Entry e = open.top();
    open.pop();
    NodeState& node = state[e.index];
    if (node.closed || e.g > node.g) continue;
    node.closed = true;
    ++path.expanded;
    if (e.index == goal) break;
    const CubeKey k = grid.key(e.index);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy && !dz) continue;
          CubeKey n{k.x + dx, k.y + dy, k.z + dz};
          if (!grid.contains(n)) continue;
          uint64_t ni = grid.index(n);
          if (!usable(ni)) continue;
          double g = e.g + kStep[std::abs(dx) + std::abs(dy) + std::abs(dz)];
          NodeState& ns = state[ni];
          if (ns.closed || g >= ns.g) continue;
          ns.g = g;
          ns.parent = e.index;
          open.push({g + octileDistance(n, to), g, ni});
        }
  }
  auto it = state.find(goal);
  if (it == state.end() || !it->second.closed) return std::nullopt;
  path.length = it->second.g;
  for (uint64_t i = goal;; i = state[i].parent) {
    path.cubes.push_back(grid.key(i));
    if (i == start) break;
  }
  std::reverse(path.cubes.begin(), path.cubes.end());
  return path;
}

}  // namespace roadmap
