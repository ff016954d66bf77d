#include "roadmap/distance_field.h"

#include <algorithm>
#include <cmath>

namespace roadmap {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kFarSquared = 1e30f;  // "no seed on this line yet", far above any grid distance
// Grids larger than this along an axis are refused: squared distances in voxel units stay exact
// integers in a float (3 * 2048^2 < 2^24).
constexpr int kMaxDim = 2048;

// Felzenszwalb-Huttenlocher: d[q] = min_p (q - p)^2 + f[p] over one line, exact for integer
// inputs (the lower envelope of parabolas). v, z: scratch of n and n + 1 entries.
void squaredDistance1d(const double* f, int n, double* d, int* v, double* z) {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (!(f[q] < kFarSquared)) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -kInf;
      z[1] = kInf;
      continue;
    }
    double s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * q - 2.0 * v[k]);
    while (s <= z[k]) {  // z[0] is -infinity: stops at k = 0
      --k;
      s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * q - 2.0 * v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  if (k < 0) {
    std::fill(d, d + n, double(kFarSquared));
    return;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    d[q] = double(q - v[k]) * (q - v[k]) + f[v[k]];
  }
}

// One pass of the separable transform along the axis of `stride` (lines of n voxels), over
// `lines` lines whose first voxels are given by first(line).
// False when the deadline passed first (the grid is then unfinished).
template <class First>
bool transformLines(std::vector<float>& grid, int n, size_t stride, size_t lines, First first, const Deadline& deadline) {
  std::vector<double> f(n), d(n), z(n + 1);
  std::vector<int> v(n);
  for (size_t line = 0; line < lines; ++line) {
    if (line % 1024 == 0 && deadline.expired()) return false;
    const size_t at = first(line);
    for (int q = 0; q < n; ++q) f[q] = grid[at + q * stride];
    squaredDistance1d(f.data(), n, d.data(), v.data(), z.data());
    for (int q = 0; q < n; ++q) grid[at + q * stride] = static_cast<float>(d[q]);
  }
  return true;
}

float roundedDown(double x) {
  float f = static_cast<float>(x);
  return f > x ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}

}  // namespace

double chooseVoxelSize(double point_radius, double arm_radius) {
  return std::clamp(point_radius + arm_radius, 8e-3, 16e-3);
}

std::unique_ptr<const DistanceField> DistanceField::build(const std::vector<Eigen::Vector3d>& points,
                                                          const DistanceFieldOptions& options, double margin) {
  if (points.empty() || options.region.isEmpty()) return nullptr;
  Eigen::AlignedBox3d cloud;
  for (const Eigen::Vector3d& p : points) cloud.extend(p);
  cloud.min().array() -= margin;
  cloud.max().array() += margin;
  const Eigen::AlignedBox3d box = options.region.intersection(cloud);
  if (box.isEmpty()) return nullptr;
  double voxel = std::max(options.voxel_size > 0 ? options.voxel_size : kFieldMinVoxel, kFieldMinVoxel);
  Eigen::Vector3i n;
  for (;; voxel *= 1.25) {
    if (voxel > kFieldMaxVoxel) return nullptr;
    for (int a = 0; a < 3; ++a) n[a] = std::max(1, static_cast<int>(std::ceil(box.sizes()[a] / voxel)));
    const double bytes = 4.0 * n[0] * n[1] * n[2];
    if (n.maxCoeff() <= kMaxDim && bytes <= static_cast<double>(options.max_bytes)) break;
  }
  std::unique_ptr<DistanceField> field(new DistanceField());
  field->origin_ = box.min();
  field->voxel_ = voxel;
  field->inv_voxel_ = 1.0 / voxel;
  field->diagonal_ = std::sqrt(3.0) * voxel;
  field->nx_ = n[0];
  field->ny_ = n[1];
  field->nz_ = n[2];
  field->box_min_ = box.min();
  field->box_max_ = box.min() + voxel * n.cast<double>();
  const size_t nx = n[0], ny = n[1], nz = n[2];
  std::vector<float>& grid = field->grid_;
  grid.assign(nx * ny * nz, kFarSquared);
  // Seeds: the voxel of each point inside the grid; a point beyond it only marks the faces it lies beyond.
  for (const Eigen::Vector3d& p : points) {
    size_t idx[3];
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      if (p[a] < field->box_min_[a]) {
        field->beyond_min_[a] = true;
        inside = false;
      }
      if (p[a] >= field->box_max_[a]) {
        field->beyond_max_[a] = true;
        inside = false;
      }
      const double u = std::floor((p[a] - field->origin_[a]) * field->inv_voxel_);
      idx[a] = static_cast<size_t>(std::clamp(u, 0.0, double(n[a] - 1)));
    }
    if (inside) grid[(idx[2] * ny + idx[1]) * nx + idx[0]] = 0.0f;
  }
  const Deadline& deadline = options.deadline;
  if (!transformLines(grid, n[0], 1, ny * nz, [&](size_t line) { return line * nx; }, deadline) ||
      !transformLines(grid, n[1], nx, nx * nz, [&](size_t line) { return (line / nx) * nx * ny + line % nx; }, deadline) ||
      !transformLines(grid, n[2], nx * ny, nx * ny, [&](size_t line) { return line; }, deadline))
    return nullptr;
  for (float& g : grid)
    g = g < kFarSquared ? roundedDown(std::sqrt(double(g)) * voxel) : std::numeric_limits<float>::infinity();
  grid.shrink_to_fit();
  return field;
}

}  // namespace roadmap
