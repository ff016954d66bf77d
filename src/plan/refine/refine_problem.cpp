#include "refine_problem.h"

#include <algorithm>
#include <cmath>

namespace roadmap::refine {

// Smoothing of |d| at coincident waypoints: sqrt(|d|^2 + eps^2).
constexpr double kSmoothing = 1e-9;
constexpr double kEllipseMargin = 1e-3;  // g >= 1e-3 f
constexpr double kProbeStep = 1e-6;      // finite-difference step of the obstacle penalty, in x

struct PathProblem::SectionMap {
  double l[2];
  double w[2];
  double dl[2][2];  // dl[i][j] = d l_i / d x_j
  double dw[2][2];  // dw[i][j] = d w_i / d x_j
};

PathProblem::PathProblem(ProblemSpec spec)
    : PathProblem(spec, withMetric(spec.metric, [](auto m) { return refineMetric<decltype(m)>(); })) {}

PathProblem::PathProblem(ProblemSpec spec, RefineMetric metric) : spec_(std::move(spec)), metric_(metric) {
  scale_ = metric_.scale;
  x0_ = encode({spec_.start});  // encode() with x0_ empty unwraps periodic coordinates from 0
}

PathProblem::SectionMap PathProblem::sectionMap(const double* x2) const {
  const double r = spec_.robot->r, s3 = std::sqrt(3.0);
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

std::vector<double> PathProblem::encode(const std::vector<ArmLengths>& waypoints) const {
  std::vector<double> x(6 * waypoints.size());
  const double r = spec_.robot->r;
  for (size_t k = 0; k < waypoints.size(); ++k)
    for (int i = 0; i < kSections; ++i) {
      double* xi = &x[6 * k + 2 * i];
      const double l1 = waypoints[k][i][0], l2 = waypoints[k][i][1];
      double f[2];
      metric_.feature(l1, l2, arcFromLengths(l1, l2, r), f);
      for (int j = 0; j < 2; ++j) {
        if (metric_.periodic[2 * i + j]) {  // the wrapped step from the previous waypoint
          const double prev = (k > 0 ? x[6 * (k - 1) + 2 * i + j] : (x0_.empty() ? 0.0 : x0_[2 * i + j])) * scale_;
          xi[j] = (prev + std::remainder(f[j] - prev, 2.0 * M_PI)) / scale_;
        } else {
          xi[j] = f[j] / scale_;
        }
      }
    }
  return x;
}

ArmLengths PathProblem::decodeOne(const double* xk) const {
  ArmLengths l;
  for (int i = 0; i < kSections; ++i) {
    SectionMap m = sectionMap(xk + 2 * i);
    l[i] = {m.l[0], m.l[1]};
  }
  return l;
}

std::vector<ArmLengths> PathProblem::decode(const double* x) const {
  std::vector<ArmLengths> out(waypoints());
  for (int k = 0; k < waypoints(); ++k) out[k] = decodeOne(x + 6 * k);
  return out;
}

double PathProblem::objective(const double* x, double* grad) const {
  const int n = waypoints();
  if (grad) std::fill(grad, grad + dims(), 0.0);
  double f = 0;
  for (int k = 0; k < n; ++k) {
    const double* a = k == 0 ? x0_.data() : x + 6 * (k - 1);
    const double* b = x + 6 * k;
    double d[6], s = kSmoothing * kSmoothing;
    for (int j = 0; j < 6; ++j) {
      d[j] = b[j] - a[j];
      s += d[j] * d[j];
    }
    const double len = std::sqrt(s);
    f += len;
    if (!grad) continue;
    for (int j = 0; j < 6; ++j) {
      grad[6 * k + j] += d[j] / len;
      if (k > 0) grad[6 * (k - 1) + j] -= d[j] / len;
    }
  }
  if (spec_.obstacles && !spec_.obstacles->empty() && spec_.obstacle_weight > 0) f += obstaclePenalty(x, grad);
  return f;
}

void PathProblem::addObjectiveHessian(const double* x, std::vector<Block>& D, std::vector<Block>& B) const {
  constexpr double kHessianFloor = 1e-3;
  for (int k = 0; k < waypoints(); ++k) {
    const double* a = k == 0 ? x0_.data() : x + 6 * (k - 1);
    Eigen::Matrix<double, 6, 1> d;
    for (int j = 0; j < 6; ++j) d[j] = x[6 * k + j] - a[j];
    const double len = std::max(d.norm(), kHessianFloor);
    Block h = (Block::Identity() - d * d.transpose() / (len * len)) / len;
    D[k] += h;
    if (k > 0) {
      D[k - 1] += h;
      B[k] -= h;
    }
  }
}

void PathProblem::waypointConstraints(int k, const double* xk, double* c, double* jac) const {
  const RobotDescription& robot = *spec_.robot;
  const Discretization& disc = spec_.disc;
  std::fill(c, c + kPerWaypoint, -1.0);
  if (jac) std::fill(jac, jac + 6 * kPerWaypoint, 0.0);
  SectionMap m[kSections];
  Bending w;
  for (int i = 0; i < kSections; ++i) {
    m[i] = sectionMap(xk + 2 * i);
    w[2 * i] = m[i].w[0];
    w[2 * i + 1] = m[i].w[1];
  }
  if (const auto& box = spec_.boxes[k]) {
    const double edge = spec_.disc.cube_size, margin = spec_.tip_margin;
    TipJet t;
    if (jac)
      t = tipJet(w, robot);
    else
      t.tip = tipOf(w, robot);
    for (int a = 0; a < 3; ++a) {
      c[2 * a] = (box->lo[a] - t.tip[a]) / edge + margin;
      c[2 * a + 1] = (t.tip[a] - box->hi[a]) / edge + margin;
      if (!jac) continue;
      for (int i = 0; i < kSections; ++i)
        for (int j = 0; j < 2; ++j) {
          double d = (t.J(a, 2 * i) * m[i].dw[0][j] + t.J(a, 2 * i + 1) * m[i].dw[1][j]) / edge;
          jac[6 * (2 * a) + 2 * i + j] = -d;
          jac[6 * (2 * a + 1) + 2 * i + j] = d;
        }
    }
  }
  if (spec_.end_direction && k + 1 == waypoints()) {
    constexpr int rd = 24;
    const Eigen::Vector3d& d = *spec_.end_direction;
    const double floor = std::max(spec_.end_cos_tolerance, -1.0);
    const double target = std::min(1.0, floor + spec_.direction_margin);
    if (jac) {
      const TangentJet t = tangentJet(w, robot);
      c[rd] = target - t.tangent.dot(d);
      for (int i = 0; i < kSections; ++i)
        for (int j = 0; j < 2; ++j) {
          double dt = 0;
          for (int a = 0; a < 3; ++a) dt += d[a] * (t.J(a, 2 * i) * m[i].dw[0][j] + t.J(a, 2 * i + 1) * m[i].dw[1][j]);
          jac[6 * rd + 2 * i + j] = -dt;
        }
    } else {
      c[rd] = target - tangentJet(w, robot).tangent.dot(d);
    }
  }
  const Ellipse& e = robot.ellipse;
  const double fscale = std::max(std::abs(e.f), 1e-12), width = disc.length_max - disc.length_min;
  for (int i = 0; i < kSections; ++i) {
    const double l1 = m[i].l[0], l2 = m[i].l[1];
    const double g1 = 2 * e.a * l1 + e.b * l2 + e.d, g2 = e.b * l1 + 2 * e.c * l2 + e.e;
    const int re = 6 + i, rr = 9 + 4 * i, rp = 21 + i;
    c[re] = -e(l1, l2) / fscale + kEllipseMargin;
    c[rr + 0] = (l1 - disc.length_max) / width;
    c[rr + 1] = (disc.length_min - l1) / width;
    c[rr + 2] = (l2 - disc.length_max) / width;
    c[rr + 3] = (disc.length_min - l2) / width;
    if (metric_.non_negative >= 0) c[rp] = -xk[2 * i + metric_.non_negative];
    if (!jac) continue;
    for (int j = 0; j < 2; ++j) {
      const int col = 2 * i + j;
      jac[6 * re + col] = -(g1 * m[i].dl[0][j] + g2 * m[i].dl[1][j]) / fscale;
      jac[6 * (rr + 0) + col] = m[i].dl[0][j] / width;
      jac[6 * (rr + 1) + col] = -m[i].dl[0][j] / width;
      jac[6 * (rr + 2) + col] = m[i].dl[1][j] / width;
      jac[6 * (rr + 3) + col] = -m[i].dl[1][j] / width;
    }
    if (metric_.non_negative >= 0) jac[6 * rp + 2 * i + metric_.non_negative] = -1.0;
  }
}

double PathProblem::maxViolation(const double* x) const {
  double worst = 0, c[kPerWaypoint];
  for (int k = 0; k < waypoints(); ++k) {
    waypointConstraints(k, x + 6 * k, c, nullptr);
    for (double v : c) worst = std::max(worst, v);
  }
  return worst;
}

// sum over obstacles and sections of ((margin - gap) / margin)^2 where the gap is below the margin.
double PathProblem::probePenalty(const ArmLengths& l) const {
  const RobotDescription& robot = *spec_.robot;
  const double margin = spec_.obstacle_margin, reach = robot.L + robot.sigma + spec_.arm_radius + margin;
  ArmPose pose = forwardKinematics(l, robot);
  double p = 0;
  for (const auto& ob : *spec_.obstacles)
    for (int i = 0; i < kSections; ++i) {
      if (ob->distanceToPoint(pose.section_base[i].p) >= reach) continue;
      double gap = ob->distanceToArc(pose.section_base[i], pose.arcs[i], robot.L) - spec_.arm_radius;
      if (gap < margin) p += (margin - gap) * (margin - gap) / (margin * margin);
    }
  return p;
}

// Probes: every waypoint and the midpoint (in lengths) of every motion; gradients by central
// differences, only where a probe is within the margin.
double PathProblem::obstaclePenalty(const double* x, double* grad) const {
  const int n = waypoints();
  const double weight = spec_.obstacle_weight;
  std::vector<double> xs(x, x + dims());
  auto probe = [&](int k, bool midpoint) {  // waypoint k, or the midpoint of the motion into it
    auto at = [&]() {
      ArmLengths b = decodeOne(&xs[6 * k]);
      if (!midpoint) return probePenalty(b);
      ArmLengths a = k == 0 ? spec_.start : decodeOne(&xs[6 * (k - 1)]);
      for (int i = 0; i < kSections; ++i)
        for (int j = 0; j < 2; ++j) b[i][j] = 0.5 * (a[i][j] + b[i][j]);
      return probePenalty(b);
    };
    double p = at();
    if (p == 0 || !grad) return p;
    const int first = midpoint && k > 0 ? 6 * (k - 1) : 6 * k;
    for (int v = first; v < 6 * k + 6; ++v) {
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

}  // namespace roadmap::refine
