#pragma once
// A Gaussian noise model in the spirit of gtsam::noiseModel::Gaussian: it owns a covariance
// Sigma and a square-root information matrix S with S^T S = Sigma^-1, and whitens errors,
// r = S e, so that 0.5 |r|^2 is the negative log-likelihood (up to a constant). Construction
// validates its input: a covariance that is not finite, symmetric and positive definite would
// otherwise turn into silent NaNs deep inside the solver.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

namespace pidloc {

// Throw std::invalid_argument naming `what` unless `covariance` is square, finite, symmetric
// (to 1e-9 relative) and positive definite.
void validateCovariance(const Eigen::MatrixXd& covariance, const char* what);
// Throw std::invalid_argument naming `what` unless every entry is finite.
void validateFinite(const Eigen::MatrixXd& values, const char* what);
// Throw std::invalid_argument naming `what` unless `sqrt_information` is finite and invertible.
void validateSqrtInformation(const Eigen::MatrixXd& sqrt_information, const char* what);

template <int Dim>
class GaussianNoise {
 public:
  using Vector = Eigen::Matrix<double, Dim, 1>;
  using Matrix = Eigen::Matrix<double, Dim, Dim>;

  static GaussianNoise fromCovariance(const Matrix& covariance) {
    validateCovariance(covariance, "GaussianNoise covariance");
    // Sigma = L L^T  =>  Sigma^-1 = L^-T L^-1, so S = L^-1 (lower triangular).
    const Matrix l = covariance.llt().matrixL();
    const Matrix s = l.template triangularView<Eigen::Lower>().solve(Matrix::Identity());
    return GaussianNoise(0.5 * (covariance + covariance.transpose()), s);
  }

  static GaussianNoise fromSqrtInformation(const Matrix& sqrt_information) {
    validateSqrtInformation(sqrt_information, "GaussianNoise sqrt information");
    const Matrix inverse = sqrt_information.inverse();
    return GaussianNoise(inverse * inverse.transpose(), sqrt_information);
  }

  static GaussianNoise fromSigmas(const Vector& sigmas) {
    validateFinite(sigmas, "GaussianNoise sigmas");
    return fromCovariance(sigmas.cwiseProduct(sigmas).asDiagonal());
  }

  static constexpr int dim() { return Dim; }
  const Matrix& covariance() const { return covariance_; }
  const Matrix& sqrtInformation() const { return sqrt_information_; }
  Matrix information() const { return sqrt_information_.transpose() * sqrt_information_; }

  Vector whiten(const Vector& error) const { return sqrt_information_ * error; }
  template <typename Derived>
  Eigen::Matrix<double, Dim, Derived::ColsAtCompileTime> whitenJacobian(
      const Eigen::MatrixBase<Derived>& jacobian) const {
    return sqrt_information_ * jacobian;
  }
  // e^T Sigma^-1 e.
  double mahalanobisSquared(const Vector& error) const { return whiten(error).squaredNorm(); }

 private:
  GaussianNoise(const Matrix& covariance, const Matrix& sqrt_information)
      : covariance_(covariance), sqrt_information_(sqrt_information) {}

  Matrix covariance_;
  Matrix sqrt_information_;
};

using GaussianNoise3 = GaussianNoise<3>;
using GaussianNoise6 = GaussianNoise<6>;

}  // namespace pidloc
