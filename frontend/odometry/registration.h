#pragma once
// Scan-to-map registration: point-to-point ICP with a Geman-McClure kernel, correspondences
// from the VoxelHashMap's 27-voxel search, Gauss-Newton on SE(3) (KISS-ICP, Vizzo et al. 2023).

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <vector>

#include "pidloc/frontend/odometry/voxel_hash_map.h"
#include "pidloc/geometry/lie.h"
#include "pidloc/geometry/pose.h"

namespace pidloc::odometry {

struct RegistrationConfig {
  int max_iterations = 500;             // KISS-ICP's; a well-predicted frame needs 5-15
  double convergence_threshold = 1e-4;  // stop when |delta| (metres and radians) falls below
  // Threads for the correspondence search and the normal equations: 0 all cores, 1 serial
  // (no TBB at all). On an idle 2-core machine TBB's 2 threads give 1.25-1.4x per frame; on a
  // loaded one nothing (bench/odometry_benchmark.cpp).
  int max_threads = 0;
};

struct RegistrationResult {
  Pose3 pose = Pose3::Identity();
  // The Gauss-Newton information sum_i w_i J_i^T J_i at the last linearisation, in the
  // (d_p, d_theta) tangent space of `pose` (geometry/lie.h's retract convention).
  Matrix6d hessian = Matrix6d::Zero();
  double weighted_sse = 0.0;  // sum_i w_i |r_i|^2 (m^2)
  double weight_sum = 0.0;    // sum_i w_i: the number of correspondences the kernel believes
  std::size_t correspondences = 0;
  int iterations = 0;
  bool converged = false;
};

class Registration {
 public:
  explicit Registration(const RegistrationConfig& config = {});
  ~Registration();
  Registration(Registration&&) noexcept;
  Registration& operator=(Registration&&) noexcept;

  // Refines `initial_guess` (the pose of the scan in the map frame) so that `source` (scan
  // frame) lands on `map`. Correspondences farther than `max_correspondence_distance` are
  // ignored; `kernel_scale` is the Geman-McClure k (metres).
  RegistrationResult align(const std::vector<Eigen::Vector3d>& source, const VoxelHashMap& map,
                           const Pose3& initial_guess, double max_correspondence_distance,
                           double kernel_scale) const;

  const RegistrationConfig& config() const { return config_; }

 private:
  struct Arena;
  RegistrationConfig config_;
  std::unique_ptr<Arena> arena_;  // max_threads threads (1: the calling thread alone)
};

}  // namespace pidloc::odometry
