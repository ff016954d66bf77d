#include "roadmap/collision/distance_field.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <functional>
#include <mutex>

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

// Scratch of one line's transform.
struct LineScratch {
  std::vector<double> f, d, z;
  std::vector<int> v;
  explicit LineScratch(int n) : f(n), d(n), z(n + 1), v(n) {}
};

// The first pass, over seeds (0) and far voxels only: the squared distance to the nearest seed on the
// line, by a sweep each way (the parabolas' envelope gives the same exact integers).
void seedDistance1d(float* line, int n) {
  int last = -1;
  for (int q = 0; q < n; ++q) {
    if (line[q] == 0.0f)
      last = q;
    else if (last >= 0)
      line[q] = float(q - last) * float(q - last);
  }
  if (last < 0) return;  // no seed: every voxel stays far
  last = -1;
  for (int q = n - 1; q >= 0; --q) {
    if (line[q] == 0.0f)
      last = q;
    else if (last >= 0 && float(last - q) * float(last - q) < line[q])
      line[q] = float(last - q) * float(last - q);
  }
}

// The transform of the line of n voxels from `at` with `stride`, in place.
void transformLine(float* grid, size_t at, size_t stride, int n, LineScratch& s) {
  for (int q = 0; q < n; ++q) s.f[q] = grid[at + q * stride];
  squaredDistance1d(s.f.data(), n, s.d.data(), s.v.data(), s.z.data());
  for (int q = 0; q < n; ++q) grid[at + q * stride] = static_cast<float>(s.d[q]);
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
  // The separable transform along x, y, then z, each pass on independent lines (exact per line, so
  // the grid is the same however the lines are shared out), then the distances in metres.
  const Deadline& deadline = options.deadline;
  std::atomic<bool> expired{false};
  std::exception_ptr failed;  // a task's failure (memory), rethrown on the calling thread
  std::mutex failed_mu;
  auto pass = [&](size_t tasks, const std::function<void(size_t, LineScratch&)>& lines, int length) {
    if (expired) return;
    runTasks(options.pool, tasks, [&](size_t task) {
      if (expired || deadline.expired()) {
        expired = true;
        return;
      }
      try {
        LineScratch scratch(length);
        lines(task, scratch);
      } catch (...) {
        std::lock_guard<std::mutex> lock(failed_mu);
        if (!failed) failed = std::current_exception();
        expired = true;
      }
    });
    if (failed) std::rethrow_exception(failed);
  };
  float* g = grid.data();
  pass(
      nz,
      [&](size_t z, LineScratch&) {
        for (size_t y = 0; y < ny; ++y) seedDistance1d(g + (z * ny + y) * nx, n[0]);
      },
      n[0]);
  pass(
      nz,
      [&](size_t z, LineScratch& s) {
        for (size_t x = 0; x < nx; ++x) transformLine(g, z * nx * ny + x, nx, n[1], s);
      },
      n[1]);
  const float far = std::numeric_limits<float>::infinity();
  pass(
      ny,
      [&](size_t y, LineScratch& s) {
        for (size_t x = 0; x < nx; ++x) {
          transformLine(g, y * nx + x, nx * ny, n[2], s);
          for (size_t z = 0, at = y * nx + x; z < nz; ++z, at += nx * ny)
            g[at] = g[at] < kFarSquared ? roundedDown(std::sqrt(double(g[at])) * voxel) : far;
        }
      },
      n[2]);
  if (expired) return nullptr;
  grid.shrink_to_fit();
  return field;
}

}  // namespace roadmap
