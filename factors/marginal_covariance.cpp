#include "pidloc/factors/marginal_covariance.h"

#include <ceres/crs_matrix.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <stdexcept>
#include <string>

#include "pidloc/factors/pose_manifold.h"

namespace pidloc {

Matrix6d poseMarginalCovariance(ceres::Problem* problem, const std::vector<double*>& pose_blocks,
                                std::size_t index) {
  if (index >= pose_blocks.size())
    throw std::out_of_range("poseMarginalCovariance: index beyond the pose blocks");
  // A constant block is known exactly: it is conditioned on like an unlisted one. Passing it to
  // Evaluate would give it zero Jacobian columns, a singular Hessian and the dense fallback.
  std::vector<double*> variable;
  variable.reserve(pose_blocks.size());
  std::size_t column = 0;
  for (std::size_t i = 0; i < pose_blocks.size(); ++i) {
    double* x = pose_blocks[i];
    if (!problem->HasParameterBlock(x))
      throw std::invalid_argument("poseMarginalCovariance: pose block " + std::to_string(i) +
                                  " is not a parameter block of the problem");
    if (problem->IsParameterBlockConstant(x)) continue;
    if (problem->ParameterBlockTangentSize(x) != kPoseTangentSize)
      throw std::invalid_argument("poseMarginalCovariance: pose block " + std::to_string(i) +
                                  " has a tangent of " +
                                  std::to_string(problem->ParameterBlockTangentSize(x)) +
                                  " values, expected a pose's 6 (PoseManifold)");
    if (i == index) column = variable.size() * kPoseTangentSize;
    variable.push_back(x);
  }
  if (problem->IsParameterBlockConstant(pose_blocks[index])) return Matrix6d::Zero();

  ceres::Problem::EvaluateOptions options;
  options.parameter_blocks = variable;
  options.apply_loss_function = true;
  ceres::CRSMatrix crs;
  problem->Evaluate(options, nullptr, nullptr, nullptr, &crs);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(crs.values.size());
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) {
      triplets.emplace_back(row, crs.cols[k], crs.values[k]);
    }
  }
  Eigen::SparseMatrix<double> j(crs.num_rows, crs.num_cols);
  j.setFromTriplets(triplets.begin(), triplets.end());
  const Eigen::SparseMatrix<double> h = j.transpose() * j;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(crs.num_cols, kPoseTangentSize);
  rhs.middleRows(column, kPoseTangentSize).setIdentity();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(h);
  Eigen::MatrixXd solution;
  if (ldlt.info() == Eigen::Success) {
    solution = ldlt.solve(rhs);
  } else {  // unobservable direction: pseudo-inverse through the dense Hessian
    solution = Eigen::MatrixXd(h).completeOrthogonalDecomposition().solve(rhs);
  }
  Matrix6d covariance = solution.middleRows(column, kPoseTangentSize);
  return 0.5 * (covariance + covariance.transpose());
}

}  // namespace pidloc
