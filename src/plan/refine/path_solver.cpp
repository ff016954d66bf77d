#include "path_solver.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace roadmap::refine {

using Clock = std::chrono::steady_clock;

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

template <int D>
double Lagrangian::evaluate(const std::vector<double>& x, std::vector<double>& grad,
                            std::vector<typename PathProblemOf<D>::Block>* diag,
                            std::vector<typename PathProblemOf<D>::Block>* sub) const {
  // The only kind of PathProblem with D variables per waypoint.
  const PathProblemOf<D>& p = static_cast<const PathProblemOf<D>&>(p_);
  const int n = p.waypoints(), m = PathProblemOf<D>::kRows;
  double c[PathProblemOf<D>::kRows], jac[D * PathProblemOf<D>::kRows];
  const bool with_grad = !grad.empty();
  double value = p.objective(x.data(), with_grad ? grad.data() : nullptr);
  if (diag) p.addObjectiveHessian(x.data(), *diag, *sub);
  for (int k = 0; k < n; ++k) {
    p.waypointConstraints(k, &x[D * k], c, with_grad ? jac : nullptr);
    for (int j = 0; j < m; ++j) {
      const double lj = lambda[m * k + j], t = lj + rho * c[j];
      if (t <= 0) {
        value -= lj * lj / (2 * rho);
        continue;
      }
      value += (t * t - lj * lj) / (2 * rho);
      if (!with_grad) continue;
      Eigen::Map<const Eigen::Matrix<double, D, 1>> row(&jac[D * j]);
      for (int v = 0; v < D; ++v) grad[D * k + v] += t * row[v];
      if (diag) (*diag)[k] += rho * row * row.transpose();
    }
  }
  return value;
}

#define ROADMAP_LAGRANGIAN_EVALUATE(D)                                                      \
  template double Lagrangian::evaluate<D>(const std::vector<double>&, std::vector<double>&, \
                                          std::vector<PathProblemOf<D>::Block>*,            \
                                          std::vector<PathProblemOf<D>::Block>*) const;
ROADMAP_LAGRANGIAN_EVALUATE(2)
ROADMAP_LAGRANGIAN_EVALUATE(4)
ROADMAP_LAGRANGIAN_EVALUATE(6)
ROADMAP_LAGRANGIAN_EVALUATE(8)
ROADMAP_LAGRANGIAN_EVALUATE(10)
#undef ROADMAP_LAGRANGIAN_EVALUATE

double Lagrangian::operator()(const std::vector<double>& x, std::vector<double>& grad) const {
  return withSectionVariables(p_.sections(), [&](auto d) { return evaluate<decltype(d)::value>(x, grad); });
}

namespace {

// Solves (H + mu I) d = -g for block-tridiagonal H (block Thomas algorithm, in order: deterministic).
template <int D>
std::vector<double> solveTridiagonal(std::vector<typename PathProblemOf<D>::Block> diag,
                                     const std::vector<typename PathProblemOf<D>::Block>& sub,
                                     const std::vector<double>& g, double mu) {
  using Block = typename PathProblemOf<D>::Block;
  using Vec = Eigen::Matrix<double, D, 1>;
  const int n = static_cast<int>(diag.size());
  std::vector<Vec> rhs(n);
  std::vector<Eigen::LDLT<Block>> fact(n);
  for (int k = 0; k < n; ++k) {
    rhs[k] = -Eigen::Map<const Vec>(&g[D * k]);
    diag[k].diagonal().array() += mu;
    if (k > 0) {  // eliminate waypoint k-1: D_k -= B_k D_{k-1}^-1 B_k^T
      diag[k] -= sub[k] * fact[k - 1].solve(sub[k].transpose());
      rhs[k] -= sub[k] * fact[k - 1].solve(rhs[k - 1]);
    }
    fact[k].compute(diag[k]);
  }
  std::vector<double> d(D * n);
  Vec next = Vec::Zero();
  for (int k = n; k-- > 0;) {
    Vec dk = fact[k].solve(rhs[k] - (k + 1 < n ? Vec(sub[k + 1].transpose() * next) : Vec::Zero()));
    for (int v = 0; v < D; ++v) d[D * k + v] = dk[v];
    next = dk;
  }
  return d;
}

// Damped Gauss-Newton on the Lagrangian with backtracking. Returns the evaluations spent.
template <int D>
int minimizeNewton(const Lagrangian& L, std::vector<double>& x, int max_iterations, double tolerance,
                   Clock::time_point deadline, double& mu) {
  using Block = typename PathProblemOf<D>::Block;
  constexpr double kMaxStep = 0.25;  // largest move of one waypoint per step, in x units
  const int n = static_cast<int>(x.size()) / D;
  std::vector<double> g(x.size()), no_grad, x_new(x.size());
  std::vector<Block> diag(n, Block::Zero()), sub(n, Block::Zero());
  double fx = L.evaluate<D>(x, g, &diag, &sub);
  int evaluations = 1;
  // Levenberg-Marquardt: a refused step raises the damping and is solved again (no step halving).
  for (int it = 0; it < max_iterations && Clock::now() < deadline; ++it) {
    bool accepted = false, converged = false;
    for (int tries = 0; tries < 10 && !accepted; ++tries) {
      std::vector<double> d = solveTridiagonal<D>(diag, sub, g, mu);
      double largest = 0;
      for (int k = 0; k < n; ++k) {
        double s2 = 0;
        for (int v = 0; v < D; ++v) s2 += d[D * k + v] * d[D * k + v];
        largest = std::max(largest, std::sqrt(s2));
      }
      if (largest > kMaxStep)
        for (double& v : d) v *= kMaxStep / largest;
      const double slope = dot(g, d);
      if (!(slope < 0) || -slope < tolerance * 1e-3 * (1.0 + std::abs(fx))) {
        converged = true;
        break;
      }
      for (size_t i = 0; i < x.size(); ++i) x_new[i] = x[i] + d[i];
      const double f_new = L.evaluate<D>(x_new, no_grad);
      ++evaluations;
      accepted = f_new <= fx + 1e-4 * slope;
      mu = accepted ? std::max(1e-6, mu * (tries == 0 ? 0.3 : 1.0)) : mu * 4;
    }
    if (!accepted || converged) break;
    x.swap(x_new);
    std::fill(diag.begin(), diag.end(), Block::Zero());
    std::fill(sub.begin(), sub.end(), Block::Zero());
    fx = L.evaluate<D>(x, g, &diag, &sub);
    ++evaluations;
  }
  return evaluations;
}

}  // namespace

SolveReport solveAugmentedLagrangian(const PathProblem& problem, std::vector<double>& x, const SolveOptions& opt,
                                     const InnerMinimizer& inner) {
  const int n = problem.waypoints(), m = problem.rowsPerWaypoint(), vars = problem.varsPerWaypoint();
  Lagrangian lagrangian(problem);
  std::vector<double>& lambda = lagrangian.lambda;
  double& rho = lagrangian.rho;
  std::vector<double> c(m);
  double mu = 1.0;  // Gauss-Newton damping, kept across outer steps
  SolveReport rep;
  double previous = INFINITY;
  for (int outer = 0; outer < opt.max_outer; ++outer) {
    rep.evaluations += inner(lagrangian, x, opt, mu);
    rep.violation = 0;
    for (int k = 0; k < n; ++k) {
      problem.waypointConstraints(k, &x[vars * k], c.data(), nullptr);
      for (int j = 0; j < m; ++j) {
        lambda[m * k + j] = std::max(0.0, lambda[m * k + j] + rho * c[j]);
        rep.violation = std::max(rep.violation, c[j]);
      }
    }
    if (Clock::now() >= opt.deadline) {
      rep.deadline_hit = true;
      break;
    }
    if (rep.violation <= opt.tolerance && outer > 0) break;
    if (rep.violation > 0.25 * previous) rho *= 10.0;
    previous = rep.violation;
  }
  return rep;
}

SolveReport solveNewton(const PathProblem& problem, std::vector<double>& x, const SolveOptions& options) {
  return withSectionVariables(problem.sections(), [&](auto d) {
    return solveAugmentedLagrangian(
        problem, x, options, [](const Lagrangian& L, std::vector<double>& xv, const SolveOptions& opt, double& mu) {
          return minimizeNewton<decltype(d)::value>(L, xv, opt.max_newton, opt.tolerance, opt.deadline, mu);
        });
  });
}

}  // namespace roadmap::refine
