#include "pidloc/factors/gaussian_noise.h"

#include <Eigen/Eigenvalues>
#include <sstream>
#include <stdexcept>

namespace pidloc {

void validateFinite(const Eigen::MatrixXd& values, const char* what) {
  if (values.allFinite()) return;
  std::ostringstream message;
  message << what << ": expected finite values, got\n" << values;
  throw std::invalid_argument(message.str());
}

void validateCovariance(const Eigen::MatrixXd& covariance, const char* what) {
  std::ostringstream message;
  message << what << ": ";
  if (covariance.rows() != covariance.cols() || covariance.rows() == 0) {
    message << "expected a non-empty square matrix, got " << covariance.rows() << "x"
            << covariance.cols();
    throw std::invalid_argument(message.str());
  }
  validateFinite(covariance, what);
  const double scale = covariance.cwiseAbs().maxCoeff();
  const double asymmetry = (covariance - covariance.transpose()).cwiseAbs().maxCoeff();
  if (asymmetry > 1e-9 * scale) {
    message << "expected a symmetric matrix, got |C - C^T|max = " << asymmetry;
    throw std::invalid_argument(message.str());
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance, Eigen::EigenvaluesOnly);
  const double smallest = eigen.eigenvalues().minCoeff();
  if (!(smallest > 0.0) || covariance.llt().info() != Eigen::Success) {
    message << "expected a positive definite matrix, got smallest eigenvalue " << smallest;
    throw std::invalid_argument(message.str());
  }
}

void validateSqrtInformation(const Eigen::MatrixXd& sqrt_information, const char* what) {
  validateFinite(sqrt_information, what);
  if (sqrt_information.rows() != sqrt_information.cols()) {
    throw std::invalid_argument(std::string(what) + ": expected a square matrix");
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(sqrt_information);
  if (!lu.isInvertible()) {
    throw std::invalid_argument(std::string(what) + ": expected an invertible matrix, got rank " +
                                std::to_string(lu.rank()));
  }
}

}  // namespace pidloc
