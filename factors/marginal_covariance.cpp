#include "pidloc/factors/marginal_covariance.h"

#include <ceres/crs_matrix.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <stdexcept>

#include "pidloc/factors/pose_manifold.h"

namespace pidloc {

Matrix6d poseMarginalCovariance(ceres::Problem* problem, const std::vector<double*>& pose_blocks,
                                std::size_t index) {
  if (index >= pose_blocks.size())
    throw std::out_of_range("poseMarginalCovariance: index beyond the pose blocks");
  ceres::Problem::EvaluateOptions options;
  options.parameter_blocks = pose_blocks;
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
  rhs.middleRows(index * kPoseTangentSize, kPoseTangentSize).setIdentity();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(h);
  Eigen::MatrixXd solution;
  if (ldlt.info() == Eigen::Success) {
    solution = ldlt.solve(rhs);
  } else {  // unobservable direction: pseudo-inverse through the dense Hessian
    solution = Eigen::MatrixXd(h).completeOrthogonalDecomposition().solve(rhs);
  }
  Matrix6d covariance = solution.middleRows(index * kPoseTangentSize, kPoseTangentSize);
  return 0.5 * (covariance + covariance.transpose());
}

}  // namespace pidloc
