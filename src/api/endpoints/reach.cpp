// POST /v1/reach (docs/spec.md 12.4): which tip directions the roadmap holds in the cube of a point, so a
// user can choose a goal direction that some configuration achieves. {"point": [x, y, z], "bins": N?}:
// the tip tangents of every configuration of the point's cube, as a histogram over N fixed directions (a
// Fibonacci sphere; each tangent counts for its nearest bin direction) and a bounded list of the tangents
// themselves (evenly spaced in id order). Obstacles play no part. Errors: invalid_field (point, bins),
// missing_field (point), unknown_field, store_damaged.
#include <cmath>

#include "answer.h"
#include "endpoints/endpoints.h"
#include "request_fields.h"

namespace roadmap::endpoints {

using nlohmann::json;

namespace {

constexpr int kDefaultBins = 64;
constexpr int kMaxBins = 2048;
constexpr size_t kMaxDirections = 256;

struct ReachRequest {
  Eigen::Vector3d point;
  int bins = kDefaultBins;
};

ReachRequest parse(const json& req) {
  expectObject(req, "", {"point", "bins"});
  ReachRequest r;
  r.point = pointField(requireField(req, "", "point"), "point");
  if (const json* b = field(req, "bins")) r.bins = static_cast<int>(integerNumber(*b, "bins", 1, kMaxBins));
  return r;
}

// n nearly evenly spread unit vectors: the Fibonacci sphere (z from 1 - 1/n down to -1 + 1/n).
std::vector<Eigen::Vector3d> binDirections(int n) {
  std::vector<Eigen::Vector3d> out(n);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, rho = std::sqrt(std::max(0.0, 1.0 - z * z)), a = golden * i;
    out[i] = Eigen::Vector3d(rho * std::cos(a), rho * std::sin(a), z);
  }
  return out;
}

struct Reach {
  CubeKey cube;
  std::vector<Eigen::Vector3d> bins;
  std::vector<uint64_t> counts;
  std::vector<Eigen::Vector3d> directions;
  uint64_t configs = 0;
};

Reach run(const Context& c, const ReachRequest& q) {
  const Roadmap& rm = c.roadmap;
  Reach out;
  out.cube = cubeOf(q.point, rm.cubeSize());
  out.bins = binDirections(q.bins);
  out.counts.assign(q.bins, 0);
  IdSpan ids = rm.configsIn(out.cube);
  rm.checkIds(ids, out.cube);
  out.configs = ids.size();
  const size_t stride = std::max<size_t>(1, (ids.size() + kMaxDirections - 1) / kMaxDirections);
  // The server's default deadline, within the caller's bound (a client gone, a batch's time).
  const Deadline deadline = c.bounds.after(c.limits.default_timeout_ms);
  for (size_t i = 0; i < ids.size(); ++i) {
    if (i % 4096 == 0 && deadline.expired())
      throw RequestError(ErrorCode::DeadlineExceeded, "the reach query exceeded its deadline");
    const Eigen::Vector3d t = tipTangent(rm.samples().pose(rm.ordinals(ids.first[i])));
    int best = 0;
    for (int b = 1; b < q.bins; ++b)
      if (t.dot(out.bins[b]) > t.dot(out.bins[best])) best = b;
    ++out.counts[best];
    if (i % stride == 0 && out.directions.size() < kMaxDirections) out.directions.push_back(t);
  }
  return out;
}

json render(const Reach& r, const Roadmap& rm) {
  json::array_t bins, directions;
  for (const Eigen::Vector3d& b : r.bins) bins.emplace_back(vec(b));
  for (const Eigen::Vector3d& d : r.directions) directions.emplace_back(vec(d));
  return {{"cube", cubeJson(r.cube)},
          {"configs", r.configs},
          {"histogram", {{"directions", std::move(bins)}, {"counts", r.counts}}},
          {"directions", std::move(directions)},
          {"roadmap", rm.id()}};
}

}  // namespace

json reach(const Context& c, const json& request) { return render(run(c, parse(request)), c.roadmap); }

}  // namespace roadmap::endpoints
