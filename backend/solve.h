#pragma once
// The one way the back end runs Ceres: quiet, SuiteSparse for the sparse solvers, the caller's
// linear solver, iteration budget and threads. Shared by the sliding window and the batch graph.

#include <ceres/ceres.h>

namespace pidloc {

inline ceres::Solver::Summary solveQuietly(ceres::Problem* problem,
                                           ceres::LinearSolverType linear_solver,
                                           int max_iterations, int num_threads) {
  ceres::Solver::Options options;
  options.linear_solver_type = linear_solver;
  options.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  options.max_num_iterations = max_iterations;
  options.num_threads = num_threads;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, problem, &summary);
  return summary;
}

}  // namespace pidloc
