#include "pidloc/backend/pose_propagation.h"

namespace pidloc {

void composeJacobians(const Pose3& a, const Pose3& b, Matrix6d* d_a, Matrix6d* d_b) {
  if (d_a) {
    d_a->setIdentity();
    d_a->block<3, 3>(0, 3) = -a.linear() * skew(b.translation());
    d_a->block<3, 3>(3, 3) = b.linear().transpose();
  }
  if (d_b) {
    d_b->setIdentity();
    d_b->block<3, 3>(0, 0) = a.linear();
  }
}

PoseWithCovariance compose(const PoseWithCovariance& a, const PoseWithCovariance& b) {
  Matrix6d d_a, d_b;
  composeJacobians(a.pose, b.pose, &d_a, &d_b);
  PoseWithCovariance c;
  c.pose = a.pose * b.pose;
  c.covariance = d_a * a.covariance * d_a.transpose() + d_b * b.covariance * d_b.transpose();
  c.covariance = 0.5 * (c.covariance + c.covariance.transpose());
  return c;
}

}  // namespace pidloc
