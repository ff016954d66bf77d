// The solver of a PathProblem: an augmented Lagrangian whose inner loop is a damped Gauss-Newton
// step on the block-tridiagonal Hessian. Single-threaded and deterministic (the deadline aside).
// The outer loop takes any inner minimizer, so that the refinement benchmark can compare others.
#pragma once

#include <chrono>
#include <functional>
#include <vector>

#include "refine_problem.h"

namespace roadmap::refine {

struct SolveOptions {
  int max_outer = 8;          // augmented Lagrangian multiplier updates
  int max_inner = 60;         // inner iterations per outer step (first-order inner loops)
  int max_newton = 30;        // inner iterations per outer step (Gauss-Newton)
  int max_evaluations = 400;  // for solvers that count evaluations only
  double tolerance = 1e-4;    // constraint violation (scaled rows, below the tip margin) and relative objective change
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
};

struct SolveReport {
  int evaluations = 0;
  double violation = 0;  // largest max(0, c) at the answer
  bool deadline_hit = false;
};

// The augmented Lagrangian of the problem for fixed multipliers and penalty; with diag and sub given,
// also its Gauss-Newton Hessian blocks (the constraints' curvature left out).
class Lagrangian {
 public:
  explicit Lagrangian(const PathProblem& problem) : lambda(problem.constraintCount(), 0.0), p_(problem) {}
  // grad empty: the value only.
  double operator()(const std::vector<double>& x, std::vector<double>& grad) const;
  // The same for the problem's own D (varsPerWaypoint()), adding the Hessian blocks when diag and sub are given.
  template <int D>
  double evaluate(const std::vector<double>& x, std::vector<double>& grad,
                  std::vector<typename PathProblemOf<D>::Block>* diag = nullptr,
                  std::vector<typename PathProblemOf<D>::Block>* sub = nullptr) const;

  std::vector<double> lambda;
  double rho = 10.0;

 private:
  const PathProblem& p_;
};

// Minimizes the Lagrangian from x (updated in place); mu: a damping the minimizer may keep across
// outer steps. Returns the evaluations spent.
using InnerMinimizer = std::function<int(const Lagrangian&, std::vector<double>& x, const SolveOptions&, double& mu)>;

// x: the seed on entry, the answer on return (may violate constraints: the caller checks).
SolveReport solveAugmentedLagrangian(const PathProblem& problem, std::vector<double>& x, const SolveOptions& options,
                                     const InnerMinimizer& inner);
// The product's solver: solveAugmentedLagrangian with the Gauss-Newton inner loop.
SolveReport solveNewton(const PathProblem& problem, std::vector<double>& x, const SolveOptions& options);

double dot(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace roadmap::refine
