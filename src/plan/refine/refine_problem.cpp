#include "refine_problem.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace roadmap::refine {

// Smoothing of |d| at coincident waypoints: sqrt(|d|^2 + eps^2).
constexpr double kSmoothing = 1e-9;
constexpr double kEllipseMargin = 1e-3;  // g >= 1e-3 f
constexpr double kProbeStep = 1e-6;      // finite-difference step of the obstacle penalty, in x

namespace {

int checkedSections(const ProblemSpec& spec) {
  if (!spec.robot) throw std::invalid_argument("refinement: no robot");
  const int n = spec.robot->sectionCount();
  if (n < 1 || n > kMaxSections)
    throw std::invalid_argument("refinement: the robot has " + std::to_string(n) + " sections (1 to " +
                                std::to_string(kMaxSections) + ")");
  auto check = [n](int got, const char* what) {
    if (got != n)
      throw std::invalid_argument(std::string("refinement: ") + what + " has " + std::to_string(got) +
                                  " sections, the robot " + std::to_string(n));
  };
  check(spec.disc.sections.size(), "the discretization");
  check(spec.start.size(), "the start");
  if (!spec.probe.empty() && spec.probe.size() != spec.boxes.size())
    throw std::invalid_argument("refinement: " + std::to_string(spec.probe.size()) + " probe flags for " +
                                std::to_string(spec.boxes.size()) + " waypoints");
  return n;
}

}  // namespace

PathProblem::PathProblem(ProblemSpec spec) : spec_(std::move(spec)), sections_(checkedSections(spec_)) {}

double PathProblem::maxViolation(const double* x) const {
  const int m = rowsPerWaypoint(), vars = varsPerWaypoint();
  double worst = 0, c[kMaxRowsPerWaypoint];
  for (int k = 0; k < waypoints(); ++k) {
    waypointConstraints(k, x + vars * k, c, nullptr);
    for (int j = 0; j < m; ++j) worst = std::max(worst, c[j]);
  }
  return worst;
}

std::unique_ptr<PathProblem> makePathProblem(ProblemSpec spec) {
  const Metric metric = spec.metric;
  return makePathProblem(std::move(spec), withMetric(metric, [](auto m) { return refineMetric<decltype(m)>(); }));
}

std::unique_ptr<PathProblem> makePathProblem(ProblemSpec spec, RefineMetric metric) {
  const int n = checkedSections(spec);
  return withSectionVariables(n, [&](auto d) -> std::unique_ptr<PathProblem> {
    return std::make_unique<PathProblemOf<decltype(d)::value>>(std::move(spec), metric);
  });
}

template <int D>
struct PathProblemOf<D>::SectionMap {
  double l[2];
  double w[2];
  double dl[2][2];  // dl[i][j] = d l_i / d x_j
  double dw[2][2];  // dw[i][j] = d w_i / d x_j
};

template <int D>
PathProblemOf<D>::PathProblemOf(ProblemSpec spec, RefineMetric metric) : PathProblem(std::move(spec)), metric_(metric) {
  if (sections() != kSections)
    throw std::invalid_argument("refinement: a program of " + std::to_string(kSections) + " sections for a robot of " +
                                std::to_string(sections()));
  scale_ = metric_.scale;
  x0_ = encode({spec_.start});  // encode() with x0_ empty unwraps periodic coordinates from 0
}

template <int D>
typename PathProblemOf<D>::SectionMap PathProblemOf<D>::sectionMap(const double* x2, int section) const {
  const double r = spec_.robot->sections[section].r, s3 = std::sqrt(3.0);
  SectionMap m;
  metric_.bending(x2, r, m.w, m.dw);
  // l2 = r v, l1 = (sqrt3 r u + r v) / 2
  m.l[1] = r * m.w[1];
  m.l[0] = 0.5 * (s3 * r * m.w[0] + m.l[1]);
  for (int j = 0; j < 2; ++j) {
    m.dl[1][j] = r * m.dw[1][j];
    m.dl[0][j] = 0.5 * (s3 * r * m.dw[0][j] + m.dl[1][j]);
  }
  return m;
}

template <int D>
std::vector<double> PathProblemOf<D>::encode(const std::vector<ArmLengths>& waypoints) const {
  std::vector<double> x(D * waypoints.size());
  for (size_t k = 0; k < waypoints.size(); ++k) {
    if (waypoints[k].size() != kSections)
      throw std::invalid_argument("refinement: waypoint " + std::to_string(k) + " has " +
                                  std::to_string(waypoints[k].size()) + " sections, the robot " +
                                  std::to_string(kSections));
    for (int i = 0; i < kSections; ++i) {
      double* xi = &x[D * k + 2 * i];
      const double l1 = waypoints[k][i][0], l2 = waypoints[k][i][1];
      double f[2];
      metric_.feature(l1, l2, arcFromLengths(l1, l2, spec_.robot->sections[i].r), f);
      for (int j = 0; j < 2; ++j) {
        if (metric_.periodic[2 * i + j]) {  // the wrapped step from the previous waypoint
          const double prev = (k > 0 ? x[D * (k - 1) + 2 * i + j] : (x0_.empty() ? 0.0 : x0_[2 * i + j])) * scale_;
          xi[j] = (prev + std::remainder(f[j] - prev, 2.0 * M_PI)) / scale_;
        } else {
          xi[j] = f[j] / scale_;
        }
      }
    }
  }
  return x;
}

template <int D>
ArmLengths PathProblemOf<D>::decodeOne(const double* xk) const {
  ArmLengths l(kSections);
  for (int i = 0; i < kSections; ++i) {
    SectionMap m = sectionMap(xk + 2 * i, i);
    l[i] = {m.l[0], m.l[1]};
  }
  return l;
}

template <int D>
std::vector<ArmLengths> PathProblemOf<D>::decode(const double* x) const {
  std::vector<ArmLengths> out(waypoints());
  for (int k = 0; k < waypoints(); ++k) out[k] = decodeOne(x + D * k);
  return out;
}

template <int D>
double PathProblemOf<D>::objective(const double* x, double* grad) const {
  const int n = waypoints();
  if (grad) std::fill(grad, grad + dims(), 0.0);
  double f = 0;
  for (int k = 0; k < n; ++k) {
    const double* a = k == 0 ? x0_.data() : x + D * (k - 1);
    const double* b = x + D * k;
    double d[D], s = kSmoothing * kSmoothing;
    for (int j = 0; j < D; ++j) {
      d[j] = b[j] - a[j];
      s += d[j] * d[j];
    }
    const double len = std::sqrt(s);
    f += len;
    if (!grad) continue;
    for (int j = 0; j < D; ++j) {
      grad[D * k + j] += d[j] / len;
      if (k > 0) grad[D * (k - 1) + j] -= d[j] / len;
    }
  }
  if (spec_.obstacles && !spec_.obstacles->empty() && spec_.obstacle_weight > 0) f += obstaclePenalty(x, grad);
  return f;
}

template <int D>
void PathProblemOf<D>::addObjectiveHessian(const double* x, std::vector<Block>& diag, std::vector<Block>& sub) const {
  constexpr double kHessianFloor = 1e-3;
  for (int k = 0; k < waypoints(); ++k) {
    const double* a = k == 0 ? x0_.data() : x + D * (k - 1);
    Eigen::Matrix<double, D, 1> d;
    for (int j = 0; j < D; ++j) d[j] = x[D * k + j] - a[j];
    const double len = std::max(d.norm(), kHessianFloor);
    Block h = (Block::Identity() - d * d.transpose() / (len * len)) / len;
    diag[k] += h;
    if (k > 0) {
      diag[k - 1] += h;
      sub[k] -= h;
    }
  }
}

template <int D>
void PathProblemOf<D>::waypointConstraints(int k, const double* xk, double* c, double* jac) const {
  constexpr int n = kSections, kEllipseRow = 6, kRangeRow = 6 + n, kNonNegativeRow = 6 + 5 * n;
  const RobotDescription& robot = *spec_.robot;
  const Discretization& disc = spec_.disc;
  std::fill(c, c + kRows, -1.0);
  if (jac) std::fill(jac, jac + D * kRows, 0.0);
  SectionMap m[n];
  Bending<D> w;
  for (int i = 0; i < n; ++i) {
    m[i] = sectionMap(xk + 2 * i, i);
    w[2 * i] = m[i].w[0];
    w[2 * i + 1] = m[i].w[1];
  }
  if (const auto& box = spec_.boxes[k]) {
    const double edge = spec_.disc.cube_size, margin = spec_.tip_margin;
    TipJet<D> t;
    if (jac)
      t = tipJet<D>(w, robot);
    else
      t.tip = tipOf<D>(w, robot);
    for (int a = 0; a < 3; ++a) {
      c[2 * a] = (box->lo[a] - t.tip[a]) / edge + margin;
      c[2 * a + 1] = (t.tip[a] - box->hi[a]) / edge + margin;
      if (!jac) continue;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < 2; ++j) {
          double d = (t.J(a, 2 * i) * m[i].dw[0][j] + t.J(a, 2 * i + 1) * m[i].dw[1][j]) / edge;
          jac[D * (2 * a) + 2 * i + j] = -d;
          jac[D * (2 * a + 1) + 2 * i + j] = d;
        }
    }
  }
  if (spec_.end_direction && k + 1 == waypoints()) {
    constexpr int rd = 6 + 6 * n;
    const Eigen::Vector3d& d = *spec_.end_direction;
    const double floor = std::max(spec_.end_cos_tolerance, -1.0);
    const double target = std::min(1.0, floor + spec_.direction_margin);
    if (jac) {
      const TangentJet<D> t = tangentJet<D>(w, robot);
      c[rd] = target - t.tangent.dot(d);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < 2; ++j) {
          double dt = 0;
          for (int a = 0; a < 3; ++a) dt += d[a] * (t.J(a, 2 * i) * m[i].dw[0][j] + t.J(a, 2 * i + 1) * m[i].dw[1][j]);
          jac[D * rd + 2 * i + j] = -dt;
        }
    } else {
      c[rd] = target - tangentJet<D>(w, robot).tangent.dot(d);
    }
  }
  for (int i = 0; i < n; ++i) {
    const Ellipse& e = robot.sections[i].ellipse;
    const SectionSampling& range = disc.sections[i];
    const double fscale = std::max(std::abs(e.f), 1e-12), width = range.length_max - range.length_min;
    const double l1 = m[i].l[0], l2 = m[i].l[1];
    const double g1 = 2 * e.a * l1 + e.b * l2 + e.d, g2 = e.b * l1 + 2 * e.c * l2 + e.e;
    const int re = kEllipseRow + i, rr = kRangeRow + 4 * i, rp = kNonNegativeRow + i;
    c[re] = -e(l1, l2) / fscale + kEllipseMargin;
    c[rr + 0] = (l1 - range.length_max) / width;
    c[rr + 1] = (range.length_min - l1) / width;
    c[rr + 2] = (l2 - range.length_max) / width;
    c[rr + 3] = (range.length_min - l2) / width;
    if (metric_.non_negative >= 0) c[rp] = -xk[2 * i + metric_.non_negative];
    if (!jac) continue;
    for (int j = 0; j < 2; ++j) {
      const int col = 2 * i + j;
      jac[D * re + col] = -(g1 * m[i].dl[0][j] + g2 * m[i].dl[1][j]) / fscale;
      jac[D * (rr + 0) + col] = m[i].dl[0][j] / width;
      jac[D * (rr + 1) + col] = -m[i].dl[0][j] / width;
      jac[D * (rr + 2) + col] = m[i].dl[1][j] / width;
      jac[D * (rr + 3) + col] = -m[i].dl[1][j] / width;
    }
    if (metric_.non_negative >= 0) jac[D * rp + 2 * i + metric_.non_negative] = -1.0;
  }
}

// sum over obstacles and sections of ((margin - gap) / margin)^2 where the gap is below the margin; *terms
// gets the pairs below it.
template <int D>
double PathProblemOf<D>::probePenalty(const ArmLengths& l, std::vector<ProbeTerm>* terms) const {
  const RobotDescription& robot = *spec_.robot;
  const double margin = spec_.obstacle_margin;
  ArmPose pose = forwardKinematics(l, robot);
  terms->clear();
  for (const auto& ob : *spec_.obstacles)
    for (int i = 0; i < kSections; ++i) {
      const SectionGeometry& section = robot.sections[i];
      const double reach = section.L + section.sigma + spec_.arm_radius + margin;
      if (ob->fartherThan(pose.section_base[i].p, reach)) continue;
      // The penalty vanishes beyond the margin: a cloud's nearest point below it, no more.
      const std::optional<NearestBall> nearest =
          ob->nearestBallToArc(pose.section_base[i], pose.arcs[i], section.L, spec_.arm_radius + margin);
      if (nearest && !nearest->within) continue;
      ProbeTerm term{ob.get(), i, std::nullopt};
      if (nearest) term.ball.emplace(nearest->centre, nearest->radius);
      terms->push_back(term);
    }
  return termsPenalty(l, *terms);
}

// The same over the given terms only, each cloud's by its ball: for lengths near those of the probe, what the
// finite differences need (the nearest point changes only where the distance has a kink).
template <int D>
double PathProblemOf<D>::termsPenalty(const ArmLengths& l, const std::vector<ProbeTerm>& terms) const {
  if (terms.empty()) return 0;
  const RobotDescription& robot = *spec_.robot;
  const double margin = spec_.obstacle_margin;
  ArmPose pose = forwardKinematics(l, robot);
  double p = 0;
  for (const ProbeTerm& t : terms) {
    const Obstacle& ob = t.ball ? static_cast<const Obstacle&>(*t.ball) : *t.obstacle;
    const double gap =
        ob.distanceToArc(pose.section_base[t.section], pose.arcs[t.section], robot.sections[t.section].L) -
        spec_.arm_radius;
    if (gap < margin) p += (margin - gap) * (margin - gap) / (margin * margin);
  }
  return p;
}

// Probes: every waypoint and the midpoint (in lengths) of every motion; gradients by central
// differences, only where a probe is within the margin.
template <int D>
double PathProblemOf<D>::obstaclePenalty(const double* x, double* grad) const {
  const int n = waypoints();
  const double weight = spec_.obstacle_weight;
  std::vector<double> xs(x, x + dims());
  std::vector<ProbeTerm> terms;
  auto probe = [&](int k, bool midpoint) {  // waypoint k, or the midpoint of the motion into it
    auto lengths = [&]() {
      ArmLengths b = decodeOne(&xs[D * k]);
      if (!midpoint) return b;
      ArmLengths a = k == 0 ? spec_.start : decodeOne(&xs[D * (k - 1)]);
      for (int i = 0; i < kSections; ++i)
        for (int j = 0; j < 2; ++j) b[i][j] = 0.5 * (a[i][j] + b[i][j]);
      return b;
    };
    auto at = [&]() { return termsPenalty(lengths(), terms); };
    double p = probePenalty(lengths(), &terms);
    if (p == 0 || !grad) return p;
    const int first = midpoint && k > 0 ? D * (k - 1) : D * k;
    for (int v = first; v < D * k + D; ++v) {
      const double keep = xs[v];
      xs[v] = keep + kProbeStep;
      double hi = at();
      xs[v] = keep - kProbeStep;
      double lo = at();
      xs[v] = keep;
      grad[v] += weight * (hi - lo) / (2 * kProbeStep);
    }
    return p;
  };
  double total = 0;
  for (int k = 0; k < n; ++k)
    if (spec_.probe.empty() || spec_.probe[k]) total += probe(k, false) + probe(k, true);
  return weight * total;
}

template class PathProblemOf<2>;
template class PathProblemOf<4>;
template class PathProblemOf<6>;
template class PathProblemOf<8>;
template class PathProblemOf<10>;

}  // namespace roadmap::refine
