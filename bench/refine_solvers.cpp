#include "refine_solvers.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <stdexcept>

#include "path_solver.h"
#ifdef ROADMAP_WITH_NLOPT
#include <nlopt.hpp>
#endif

namespace roadmap::bench {

namespace {

using refine::dot;
using refine::Lagrangian;
using refine::PathProblem;
using refine::SolveOptions;
using refine::SolveReport;
using Clock = std::chrono::steady_clock;
using Function = std::function<double(const std::vector<double>&, std::vector<double>&)>;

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
    const double gamma =
        S.empty() ? 1.0 / std::max(1.0, std::sqrt(dot(g, g))) : dot(S.back(), Y.back()) / dot(Y.back(), Y.back());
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

SolveReport solveLbfgs(const PathProblem& problem, std::vector<double>& x, const SolveOptions& options) {
  return refine::solveAugmentedLagrangian(
      problem, x, options, [](const Lagrangian& L, std::vector<double>& xv, const SolveOptions& opt, double&) {
        return minimizeLbfgs([&](const std::vector<double>& v, std::vector<double>& g) { return L(v, g); }, xv,
                             opt.max_inner, opt.tolerance, opt.deadline);
      });
}

#ifdef ROADMAP_WITH_NLOPT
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
    const int per = problem.rowsPerWaypoint(), vars = problem.varsPerWaypoint();
    std::vector<double> jac(vars * per);
    if (grad) std::fill(grad, grad + static_cast<size_t>(m) * dims, 0.0);
    for (int k = 0; k < problem.waypoints(); ++k) {
      problem.waypointConstraints(k, xv + vars * k, c + per * k, grad ? jac.data() : nullptr);
      if (!grad) continue;
      for (int j = 0; j < per; ++j)
        for (int v = 0; v < vars; ++v) grad[static_cast<size_t>(per * k + j) * dims + vars * k + v] = jac[vars * j + v];
    }
  };
  using Objective = decltype(objective);
  using Constraints = decltype(constraints);
  solver.set_min_objective([](unsigned n, const double* xv, double* grad,
                              void* data) { return (*static_cast<Objective*>(data))(n, xv, grad); },
                           &objective);
  solver.add_inequality_mconstraint([](unsigned mm, double* c, unsigned n, const double* xv, double* grad,
                                       void* data) { (*static_cast<Constraints*>(data))(mm, c, n, xv, grad); },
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

SolveReport solveSlsqp(const PathProblem& problem, std::vector<double>& x, const SolveOptions& options) {
  return solveNlopt(problem, x, nlopt::LD_SLSQP, options);
}
SolveReport solveMma(const PathProblem& problem, std::vector<double>& x, const SolveOptions& options) {
  return solveNlopt(problem, x, nlopt::LD_MMA, options);
}
#endif

struct NamedSolver {
  const char* name;
  PathSolverFn fn;
};
const NamedSolver kSolvers[] = {
    {"newton", refine::solveNewton},
    {"al", solveLbfgs},
#ifdef ROADMAP_WITH_NLOPT
    {"slsqp", solveSlsqp},
    {"mma", solveMma},
#endif
};

}  // namespace

PathSolverFn refineSolverByName(const std::string& name) {
  for (const NamedSolver& s : kSolvers)
    if (name == s.name) return s.fn;
  std::string known;
  for (const std::string& n : refineSolverNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown refine solver '" + name + "' (known: " + known + ")");
}

std::vector<std::string> refineSolverNames() {
  std::vector<std::string> names;
  for (const NamedSolver& s : kSolvers) names.push_back(s.name);
  return names;
}

}  // namespace roadmap::bench
