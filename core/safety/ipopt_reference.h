// The Ipopt reference solve (DESIGN.md §1: "Ipopt reference solve (small swarms, tests)"): one
// drone's MPC problem (drone_solver.h) as the exact NLP, smooth quadratic constraints in squared
// norms, solved by Ipopt's interior-point method with MUMPS. It is the yardstick for our ADMM
// solver's objective, feasibility and speed on the same problems; it is not used for shows.
#pragma once

#include <Eigen/Core>

#include "core/common/error.h"
#include "core/safety/drone_solver.h"

namespace swan::safety {

struct IpoptReferenceResult {
  Eigen::Matrix<double, 3, kFreeCount> free = Eigen::Matrix<double, 3, kFreeCount>::Zero();
  double cost = 0.0;           // the same objective as HorizonSolver::Cost
  double max_violation = 0.0;  // HorizonSolver::MaxViolation of the result
  bool solved = false;         // Ipopt reported an optimal (or acceptable) point
  int iterations = 0;
  double time_ms = 0.0;
};

// Solves `problem` from its warm start. kUnavailable when this build has no Ipopt; kInternal
// when Ipopt cannot be initialised. An Ipopt failure to converge is not an error: solved = false.
Expected<IpoptReferenceResult> SolveWithIpopt(const HorizonSolver& solver,
                                              const DroneProblem& problem);

}  // namespace swan::safety
