#pragma once
// pidloc's AbsolutePoseFactor (a PIDLoc x-y-yaw fix) as a GTSAM factor on a gtsam::Pose3, for
// GTSAM 4.2 (boost::optional Jacobians) and 4.3 (OptionalMatrixType).
//
//   graph.emplace_shared<pidloc::GtsamAbsolutePoseFactor>(X(1), fix, fix_covariance);
//
// The error is pidloc's, unwhitened (GTSAM whitens with the noise model, here the fix's
// covariance; wrap it in gtsam::noiseModel::Robust for a robust fix). Its Jacobian is pidloc's
// carried into GTSAM's tangent by tangent.h: H_gtsam = H_pidloc [0 R; I 0].

#include <gtsam/config.h>
#include <gtsam/geometry/Pose3.h>
#include <gtsam/nonlinear/NonlinearFactor.h>

#include "pidloc/factors/absolute_pose_factor.h"
#include "pidloc/gtsam/tangent.h"

namespace pidloc {

inline Pose3 fromGtsam(const gtsam::Pose3& x) {
  Pose3 pose = Pose3::Identity();
  pose.linear() = x.rotation().matrix();
  pose.translation() = x.translation();
  return pose;
}

class GtsamAbsolutePoseFactor : public gtsam::NoiseModelFactor1<gtsam::Pose3> {
 public:
  using Base = gtsam::NoiseModelFactor1<gtsam::Pose3>;

  // `noise` defaults to the Gaussian of `covariance` (x, y, yaw in the map frame).
  GtsamAbsolutePoseFactor(gtsam::Key key, const Pose2& measured, const Eigen::Matrix3d& covariance,
                          const gtsam::SharedNoiseModel& noise = nullptr)
      : Base(noise ? noise : gtsam::noiseModel::Gaussian::Covariance(covariance), key),
        factor_(measured, covariance) {}

#if GTSAM_VERSION_MAJOR > 4 || (GTSAM_VERSION_MAJOR == 4 && GTSAM_VERSION_MINOR >= 3)
  using Base::evaluateError;  // 4.3's overloads without H and with Matrix& H
  gtsam::Vector evaluateError(const gtsam::Pose3& x, gtsam::OptionalMatrixType H) const override {
    return error(x, H);
  }
#else
  gtsam::Vector evaluateError(const gtsam::Pose3& x,
                              boost::optional<gtsam::Matrix&> H = boost::none) const override {
    return error(x, H ? &*H : nullptr);
  }
#endif

  const AbsolutePoseFactor& factor() const {
    return factor_;
  }

 private:
  gtsam::Vector error(const gtsam::Pose3& x, gtsam::Matrix* H) const {
    const Pose3 pose = fromGtsam(x);
    AbsolutePoseFactor::Jacobian h;
    const Eigen::Vector3d e = factor_.error(pose, H ? &h : nullptr);
    if (H) *H = gtsamJacobian<3>(h, pose);
    return e;
  }

  AbsolutePoseFactor factor_;
};

}  // namespace pidloc
