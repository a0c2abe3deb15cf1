#pragma once
// HeightFactor: the vehicle rides a known height above the terrain, whose height under it a
// terrain model (DEM) gives -- on a 6-DoF pose state. It holds z, which neither the satellite
// view nor gravity can see, and which LiDAR odometry lets drift.
//
// Measured: the terrain near the vehicle as the DEM's tangent plane at a point c (height h_c,
//           gradient g = dh/d(x, y) there), and the body's height m above the ground under it.
// State:    T = (p, R), parameter block [px py pz qx qy qz qw].
// Error:    e(T) = p_z - (h_c + g . (p_xy - c)) - m.
//           The plane is the DEM linearized where the vehicle was predicted to be; over the
//           metres an estimate moves within one window the DEM's curvature does not matter. m
//           is measured along the vertical: on a slope of angle a the ground contact sits
//           m (1 - cos a) lower than assumed, 4 mm for 5 degrees and m = 0.9 m.
// Residual: r = e / sigma.
// Jacobian in the tangent d = (d_p, d_theta), x [+] d = (p + d_p, R Exp(d_theta)):
//           de/dd_p = [-g_x, -g_y, 1],   de/dd_theta = 0.
//
// Two interfaces, as AbsolutePoseFactor: ceres::CostFunction (whitened residual, ambient
// Jacobian) and GTSAM's evaluateError (unwhitened error, H = de/dd).

#include "pidloc/factors/unary_pose_factor.h"

namespace pidloc {

struct TerrainPlane {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();    // c, map frame
  double height = 0.0;                                 // h_c, map-frame z of the ground at c
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();  // g
  double heightAt(const Eigen::Vector2d& p) const { return height + gradient.dot(p - centre); }
};

class HeightFactor final : public UnaryPoseFactor<HeightFactor, 1> {
 public:
  // Throws std::invalid_argument for a non-finite plane or height, or sigma not finite and > 0.
  HeightFactor(const TerrainPlane& terrain, double body_height, double sigma_m,
               const MEstimator& estimator = MEstimator::none());

  const TerrainPlane& terrain() const { return terrain_; }
  double bodyHeight() const { return body_height_; }

  // Unwhitened error e(x); H (1x6) = de/dd in pidloc's tangent.
  Error error(const Pose3& x, Jacobian* H = nullptr) const;

 private:
  TerrainPlane terrain_;
  double body_height_;
};

}  // namespace pidloc
