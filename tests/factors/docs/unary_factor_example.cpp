// A factor of one's own, derived from UnaryPoseFactor with error() declared as
// factors/unary_pose_factor.h prints it (docs_test.cpp checks the printed copy).
#include <gtest/gtest.h>

#include "pidloc/factors/unary_pose_factor.h"

namespace pidloc {
namespace {

// The map-frame easting alone: e = p_x - easting, H = [1 0 0 0 0 0].
class EastingReading final : public UnaryPoseFactor<EastingReading, 1> {
 public:
  EastingReading(double easting, double sigma)
      : UnaryPoseFactor(RobustNoise<1>(GaussianNoise<1>::fromSigmas(Error(sigma)))),
        easting_(easting) {}
  // [doc:factors/unary_pose_factor.h]
  Error error(const Pose3& x, Jacobian* H) const;
  // [/doc:factors/unary_pose_factor.h]

 private:
  double easting_;
};

EastingReading::Error EastingReading::error(const Pose3& x, Jacobian* H) const {
  if (H) *H = Jacobian::Unit(0);
  return Error(x.translation().x() - easting_);
}

// Ceres reaches the declared error() through UnaryPoseFactor::Evaluate: r = e / sigma, and the
// ambient Jacobian is S H (dd/dx).
TEST(DocsExamples, AFactorWithTheDeclaredErrorIsACeresCostFunction) {
  const EastingReading factor(2.0, 0.5);
  double x[kPoseAmbientSize];
  poseToParameters(toPose3({3.0, 1.0, 0.4}), x);
  const double* parameters[] = {x};
  double residual = 0.0, jacobian[kPoseAmbientSize];
  double* jacobians[] = {jacobian};
  ASSERT_TRUE(factor.Evaluate(parameters, &residual, jacobians));
  EXPECT_NEAR(residual, (3.0 - 2.0) / 0.5, 1e-12);
  EXPECT_NEAR(jacobian[0], 1.0 / 0.5, 1e-12);  // d r / d p_x
  EXPECT_NEAR(jacobian[1], 0.0, 1e-12);
}

}  // namespace
}  // namespace pidloc
