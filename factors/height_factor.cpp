#include "pidloc/factors/height_factor.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pidloc {
namespace {
GaussianNoise<1> sigmaNoise(double sigma_m) {
  if (!(sigma_m > 0.0) || !std::isfinite(sigma_m)) {
    throw std::invalid_argument("HeightFactor: sigma must be finite and > 0 metres, got " +
                                std::to_string(sigma_m));
  }
  return GaussianNoise<1>::fromSigmas(Eigen::Matrix<double, 1, 1>(sigma_m));
}
}  // namespace

HeightFactor::HeightFactor(const TerrainPlane& terrain, double body_height, double sigma_m,
                           const MEstimator& estimator)
    : UnaryPoseFactor(RobustNoise<1>(sigmaNoise(sigma_m), estimator)),
      terrain_(terrain),
      body_height_(body_height) {
  validateFinite(
      Eigen::Matrix<double, 6, 1>(terrain.centre.x(), terrain.centre.y(), terrain.height,
                                  terrain.gradient.x(), terrain.gradient.y(), body_height),
      "HeightFactor terrain plane and body height");
}

HeightFactor::Error HeightFactor::error(const Pose3& x, Jacobian* H) const {
  const Eigen::Vector3d& p = x.translation();
  if (H) {
    H->setZero();
    (*H)(0, 0) = -terrain_.gradient.x();
    (*H)(0, 1) = -terrain_.gradient.y();
    (*H)(0, 2) = 1.0;
  }
  return Error(p.z() - terrain_.heightAt(p.head<2>()) - body_height_);
}

}  // namespace pidloc
