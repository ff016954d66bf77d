// Solvers for a PathProblem, all single-threaded and deterministic: an augmented Lagrangian
// whose inner loop is a damped Gauss-Newton step on the block-tridiagonal Hessian (the default),
// the same with an L-BFGS inner loop, and NLopt's SLSQP and MMA for comparison.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "refine_problem.h"

namespace roadmap::refine {

enum class Solver { AugmentedLagrangianNewton, AugmentedLagrangian, NloptSlsqp, NloptMma };
Solver solverByName(const std::string& name);  // "newton", "al", "slsqp", "mma"; throws std::invalid_argument
const char* solverName(Solver s);

struct SolveOptions {
  int max_outer = 8;          // augmented Lagrangian multiplier updates
  int max_inner = 60;         // inner iterations per outer step (L-BFGS)
  int max_newton = 30;        // inner iterations per outer step (Gauss-Newton)
  int max_evaluations = 400;  // NLopt
  double tolerance = 1e-4;    // constraint violation (scaled rows, below the tip margin) and relative objective change
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
};

struct SolveReport {
  int evaluations = 0;
  double violation = 0;  // largest max(0, c) at the answer
  bool deadline_hit = false;
};

// x: the seed on entry, the answer on return (may violate constraints: the caller checks).
SolveReport solve(const PathProblem& problem, std::vector<double>& x, Solver solver, const SolveOptions& options);

}  // namespace roadmap::refine
