#pragma once
// UnaryPoseFactor: what every factor on one pose shares (GTSAM's NoiseModelFactor1): the noise
// model, GTSAM's evaluateError, and Ceres' Evaluate, all from the derived factor's unwhitened
// error e(x) and its Jacobian H = de/dd in pidloc's tangent x [+] d = (p + d_p, R Exp(d_theta)),
//
//   Error error(const Pose3& x, Jacobian* H) const;
//
// Ceres gets the whitened residual r = S e and the ambient Jacobian S H (dd/dx)
// (pose_manifold.h). The robust part of the noise model is Ceres' loss beside the factor: add
// factors with addFactor() (add_factor.h), which passes it.

#include <ceres/sized_cost_function.h>

#include "pidloc/factors/pose_manifold.h"
#include "pidloc/factors/robust_noise.h"
#include "pidloc/geometry/pose.h"

namespace pidloc {

template <typename Derived, int Dim>
class UnaryPoseFactor : public ceres::SizedCostFunction<Dim, kPoseAmbientSize> {
 public:
  using Error = Eigen::Matrix<double, Dim, 1>;
  using Jacobian = Eigen::Matrix<double, Dim, kPoseTangentSize>;

  explicit UnaryPoseFactor(const RobustNoise<Dim>& noise) : noise_(noise) {}

  const RobustNoise<Dim>& noiseModel() const { return noise_; }

  // GTSAM-style spelling of the derived factor's error().
  Eigen::VectorXd evaluateError(const Pose3& x, Eigen::MatrixXd* H = nullptr) const {
    Jacobian j;
    const Error e = derived().error(x, H ? &j : nullptr);
    if (H) *H = j;
    return e;
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Pose3 x = poseFromParameters(parameters[0]);
    const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    Jacobian h;
    const Error e = derived().error(x, want_jacobian ? &h : nullptr);
    Eigen::Map<Error>{residuals} = noise_.whiten(e);
    if (want_jacobian) {
      const Jacobian whitened = noise_.gaussian().sqrtInformation() * h;
      ambientJacobian<Dim>(parameters[0], whitened, jacobians[0]);
    }
    return true;
  }

 private:
  const Derived& derived() const { return static_cast<const Derived&>(*this); }

  RobustNoise<Dim> noise_;
};

}  // namespace pidloc
