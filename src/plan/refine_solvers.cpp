#include "refine_solvers.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <stdexcept>

#include <Eigen/Dense>
#include <nlopt.hpp>

namespace roadmap::refine {

using Clock = std::chrono::steady_clock;

Solver solverByName(const std::string& name) {
  if (name == "newton") return Solver::AugmentedLagrangianNewton;
  if (name == "al") return Solver::AugmentedLagrangian;
  if (name == "slsqp") return Solver::NloptSlsqp;
  if (name == "mma") return Solver::NloptMma;
  throw std::invalid_argument("unknown refine solver '" + name + "' (al, slsqp, mma)");
}

const char* solverName(Solver s) {
  switch (s) {
    case Solver::AugmentedLagrangianNewton: return "newton";
    case Solver::AugmentedLagrangian: return "al";
    case Solver::NloptSlsqp: return "slsqp";
    case Solver::NloptMma: return "mma";
  }
  return "al";
}

namespace {

using Function = std::function<double(const std::vector<double>&, std::vector<double>&)>;

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

// Limited-memory BFGS with Armijo backtracking. Returns the evaluations spent.
int minimizeLbfgs(const Function& f, std::vector<double>& x, int max_iterations, double tolerance,
                  Clock::time_point deadline) {
  constexpr size_t kHistory = 8;
  const size_t n = x.size();
  std::vector<double> g(n), g_new(n), d(n), x_new(n);
  std::deque<std::vector<double>> S, Y;
  double fx = f(x, g);
  int evaluations = 1;
  for (int it = 0; it < max_iterations && Clock::now() < deadline; ++it) {
    // two-loop recursion: d = -H g
    for (size_t i = 0; i < n; ++i) d[i] = -g[i];
    std::vector<double> alpha(S.size());
    for (size_t j = S.size(); j-- > 0;) {
      alpha[j] = dot(S[j], d) / dot(Y[j], S[j]);
      for (size_t i = 0; i < n; ++i) d[i] -= alpha[j] * Y[j][i];
    }
    const double gamma = S.empty() ? 1.0 / std::max(1.0, std::sqrt(dot(g, g))) : dot(S.back(), Y.back()) / dot(Y.back(), Y.back());
    for (double& v : d) v *= gamma;
    for (size_t j = 0; j < S.size(); ++j) {
      double beta = dot(Y[j], d) / dot(Y[j], S[j]);
      for (size_t i = 0; i < n; ++i) d[i] += (alpha[j] - beta) * S[j][i];
    }
    double slope = dot(g, d);
    if (!(slope < 0)) {  // not a descent direction: restart from steepest descent
      S.clear(), Y.clear();
      for (size_t i = 0; i < n; ++i) d[i] = -g[i] / std::max(1.0, std::sqrt(dot(g, g)));
      slope = dot(g, d);
    }
    double step = 1.0, f_new = fx;
    bool accepted = false;
    for (int tries = 0; tries < 30; ++tries, step *= 0.5) {
      for (size_t i = 0; i < n; ++i) x_new[i] = x[i] + step * d[i];
      f_new = f(x_new, g_new);
      ++evaluations;
      if (f_new <= fx + 1e-4 * step * slope) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    std::vector<double> s(n), y(n);
    for (size_t i = 0; i < n; ++i) s[i] = x_new[i] - x[i], y[i] = g_new[i] - g[i];
    const bool small = fx - f_new <= tolerance * 1e-3 * (1.0 + std::abs(fx));
    x.swap(x_new), g.swap(g_new);
    fx = f_new;
    if (dot(s, y) > 1e-12 * std::sqrt(dot(s, s) * dot(y, y))) {
      S.push_back(std::move(s)), Y.push_back(std::move(y));
      if (S.size() > kHistory) S.pop_front(), Y.pop_front();
    }
    if (small) break;
  }
  return evaluations;
}

using Block = PathProblem::Block;

// The augmented Lagrangian of the problem for fixed multipliers and penalty; with D and B given,
// also its Gauss-Newton Hessian blocks (the constraints' curvature left out).
class Lagrangian {
 public:
  explicit Lagrangian(const PathProblem& problem) : p_(problem), lambda(problem.constraintCount(), 0.0) {}
  // grad empty: the value only.
  double operator()(const std::vector<double>& x, std::vector<double>& grad, std::vector<Block>* D = nullptr,
                    std::vector<Block>* B = nullptr) const {
    const int n = p_.waypoints(), m = PathProblem::kPerWaypoint;
    double c[PathProblem::kPerWaypoint], jac[6 * PathProblem::kPerWaypoint];
    const bool with_grad = !grad.empty();
    double value = p_.objective(x.data(), with_grad ? grad.data() : nullptr);
    if (D) p_.addObjectiveHessian(x.data(), *D, *B);
    for (int k = 0; k < n; ++k) {
      p_.waypointConstraints(k, &x[6 * k], c, with_grad ? jac : nullptr);
      for (int j = 0; j < m; ++j) {
        const double lj = lambda[m * k + j], t = lj + rho * c[j];
        if (t <= 0) {
          value -= lj * lj / (2 * rho);
          continue;
        }
        value += (t * t - lj * lj) / (2 * rho);
        if (!with_grad) continue;
        Eigen::Map<const Eigen::Matrix<double, 6, 1>> row(&jac[6 * j]);
        for (int v = 0; v < 6; ++v) grad[6 * k + v] += t * row[v];
        if (D) (*D)[k] += rho * row * row.transpose();
      }
    }
    return value;
  }

 private:
  const PathProblem& p_;

 public:
  std::vector<double> lambda;
  double rho = 10.0;
};

// Solves (H + mu I) d = -g for block-tridiagonal H (block Thomas algorithm, in order: deterministic).
std::vector<double> solveTridiagonal(std::vector<Block> D, const std::vector<Block>& B, const std::vector<double>& g,
                                     double mu) {
  const int n = static_cast<int>(D.size());
  using Vec = Eigen::Matrix<double, 6, 1>;
  std::vector<Vec> rhs(n);
  std::vector<Eigen::LDLT<Block>> fact(n);
  for (int k = 0; k < n; ++k) {
    rhs[k] = -Eigen::Map<const Vec>(&g[6 * k]);
    D[k].diagonal().array() += mu;
    if (k > 0) {  // eliminate waypoint k-1: D_k -= B_k D_{k-1}^-1 B_k^T
      D[k] -= B[k] * fact[k - 1].solve(B[k].transpose());
      rhs[k] -= B[k] * fact[k - 1].solve(rhs[k - 1]);
    }
    fact[k].compute(D[k]);
  }
  std::vector<double> d(6 * n);
  Vec next = Vec::Zero();
  for (int k = n; k-- > 0;) {
    Vec dk = fact[k].solve(rhs[k] - (k + 1 < n ? Vec(B[k + 1].transpose() * next) : Vec::Zero()));
    for (int v = 0; v < 6; ++v) d[6 * k + v] = dk[v];
    next = dk;
  }
  return d;
}

// Damped Gauss-Newton on the Lagrangian with backtracking. Returns the evaluations spent.
int minimizeNewton(const Lagrangian& L, std::vector<double>& x, int max_iterations, double tolerance,
                   Clock::time_point deadline, double& mu) {
  constexpr double kMaxStep = 0.25;  // largest move of one waypoint per step, in x units
  const int n = static_cast<int>(x.size()) / 6;
  std::vector<double> g(x.size()), no_grad, x_new(x.size());
  std::vector<Block> D(n, Block::Zero()), B(n, Block::Zero());
  double fx = L(x, g, &D, &B);
  int evaluations = 1;
  // Levenberg-Marquardt: a refused step raises the damping and is solved again (no step halving).
  for (int it = 0; it < max_iterations && Clock::now() < deadline; ++it) {
    bool accepted = false, converged = false;
    for (int tries = 0; tries < 10 && !accepted; ++tries) {
      std::vector<double> d = solveTridiagonal(D, B, g, mu);
      double largest = 0;
      for (int k = 0; k < n; ++k) {
        double s2 = 0;
        for (int v = 0; v < 6; ++v) s2 += d[6 * k + v] * d[6 * k + v];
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
      const double f_new = L(x_new, no_grad);
      ++evaluations;
      accepted = f_new <= fx + 1e-4 * slope;
      mu = accepted ? std::max(1e-6, mu * (tries == 0 ? 0.3 : 1.0)) : mu * 4;
    }
    if (!accepted || converged) break;
    x.swap(x_new);
    std::fill(D.begin(), D.end(), Block::Zero());
    std::fill(B.begin(), B.end(), Block::Zero());
    fx = L(x, g, &D, &B);
    ++evaluations;
  }
  return evaluations;
}

SolveReport solveAugmentedLagrangian(const PathProblem& problem, std::vector<double>& x, const SolveOptions& opt,
                                     bool newton) {
  const int n = problem.waypoints(), m = PathProblem::kPerWaypoint;
  Lagrangian lagrangian(problem);
  std::vector<double>& lambda = lagrangian.lambda;
  double& rho = lagrangian.rho;
  std::vector<double> c(m);
  double mu = 1.0;  // Gauss-Newton damping, kept across outer steps
  SolveReport rep;
  double previous = INFINITY;
  for (int outer = 0; outer < opt.max_outer; ++outer) {
    rep.evaluations += newton ? minimizeNewton(lagrangian, x, opt.max_newton, opt.tolerance, opt.deadline, mu)
                              : minimizeLbfgs([&](const std::vector<double>& xv, std::vector<double>& g) {
                                  return lagrangian(xv, g);
                                }, x, opt.max_inner, opt.tolerance, opt.deadline);
    rep.violation = 0;
    for (int k = 0; k < n; ++k) {
      problem.waypointConstraints(k, &x[6 * k], c.data(), nullptr);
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

SolveReport solveNlopt(const PathProblem& problem, std::vector<double>& x, nlopt::algorithm algorithm,
                       const SolveOptions& opt) {
  const unsigned dims = problem.dims(), m = problem.constraintCount();
  nlopt::opt solver(algorithm, dims);
  SolveReport rep;
  auto objective = [&](unsigned, const double* xv, double* grad) {
    ++rep.evaluations;
    return problem.objective(xv, grad);
  };
  auto constraints = [&](unsigned, double* c, unsigned, const double* xv, double* grad) {
    const int per = PathProblem::kPerWaypoint;
    std::vector<double> jac(6 * per);
    if (grad) std::fill(grad, grad + static_cast<size_t>(m) * dims, 0.0);
    for (int k = 0; k < problem.waypoints(); ++k) {
      problem.waypointConstraints(k, xv + 6 * k, c + per * k, grad ? jac.data() : nullptr);
      if (!grad) continue;
      for (int j = 0; j < per; ++j)
        for (int v = 0; v < 6; ++v) grad[static_cast<size_t>(per * k + j) * dims + 6 * k + v] = jac[6 * j + v];
    }
  };
  using Objective = decltype(objective);
  using Constraints = decltype(constraints);
  solver.set_min_objective(
      [](unsigned n, const double* xv, double* grad, void* data) { return (*static_cast<Objective*>(data))(n, xv, grad); },
      &objective);
  solver.add_inequality_mconstraint(
      [](unsigned mm, double* c, unsigned n, const double* xv, double* grad, void* data) {
        (*static_cast<Constraints*>(data))(mm, c, n, xv, grad);
      },
      &constraints, std::vector<double>(m, opt.tolerance));
  solver.set_ftol_rel(opt.tolerance * 1e-3);
  solver.set_maxeval(opt.max_evaluations);
  double remaining = std::chrono::duration<double>(opt.deadline - Clock::now()).count();
  if (remaining < 1e6) solver.set_maxtime(std::max(1e-3, remaining));
  double value = 0;
  std::vector<double> best = x;
  try {
    solver.optimize(x, value);
  } catch (const std::exception&) {
    // roundoff or forced stop: x holds the last iterate, which the caller checks like any other
  }
  rep.violation = problem.maxViolation(x.data());
  rep.deadline_hit = Clock::now() >= opt.deadline;
  return rep;
}

}  // namespace

SolveReport solve(const PathProblem& problem, std::vector<double>& x, Solver solver, const SolveOptions& options) {
  switch (solver) {
    case Solver::AugmentedLagrangianNewton: return solveAugmentedLagrangian(problem, x, options, true);
    case Solver::AugmentedLagrangian: return solveAugmentedLagrangian(problem, x, options, false);
    case Solver::NloptSlsqp: return solveNlopt(problem, x, nlopt::LD_SLSQP, options);
    case Solver::NloptMma: return solveNlopt(problem, x, nlopt::LD_MMA, options);
  }
  return {};
}

}  // namespace roadmap::refine
