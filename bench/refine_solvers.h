// Refinement solvers to compare with the product's (path_solver.h), for roadmap-bench --refine-solvers:
// the augmented Lagrangian with an L-BFGS inner loop, and NLopt's SLSQP and MMA when NLopt is found.
#pragma once

#include <string>
#include <vector>

#include "roadmap/refine/refine.h"

namespace roadmap::bench {

// "newton" (the product's), "al", and where built with NLopt "slsqp" and "mma". Throws
// std::invalid_argument naming the solvers known.
PathSolverFn refineSolverByName(const std::string& name);
std::vector<std::string> refineSolverNames();

}  // namespace roadmap::bench
