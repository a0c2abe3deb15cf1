#include "pidloc/frontend/odometry/registration.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>  // parallel_deterministic_reduce
#include <tbb/task_arena.h>

#include <Eigen/Cholesky>

namespace pidloc::odometry {

struct Registration::Arena {
  explicit Arena(int threads) : arena(threads > 0 ? threads : tbb::task_arena::automatic) {}
  tbb::task_arena arena;
};

namespace {

struct LinearSystem {
  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  double weighted_sse = 0.0;
  double weight_sum = 0.0;
  std::size_t count = 0;

  LinearSystem& operator+=(const LinearSystem& other) {
    H += other.H;
    g += other.g;
    weighted_sse += other.weighted_sse;
    weight_sum += other.weight_sum;
    count += other.count;
    return *this;
  }
};

// Gauss-Newton on SE(3) for point-to-point ICP with a Geman-McClure kernel.
//
// Let x = (t, R) be the pose of the scan in the map frame, p_i a source point (scan frame) and
// q_i the map point nearest to x * p_i. The residual is
//
//   r_i(x) = R p_i + t - q_i                                              (3-vector, metres)
//
// and the cost is E(x) = sum_i rho(|r_i|^2) with the Geman-McClure function of scale k
//
//   rho(s) = k^2 s / (k^2 + s),      rho'(s) = (k^2 / (k^2 + s))^2 =: w_i,
//
// quadratic for |r| << k and saturating at k^2 for |r| >> k, so that outliers (moving cars,
// vegetation, wrong matches) stop pulling instead of being cut at a hard gate. (KISS-ICP writes
// w = k^2 / (k + s)^2, which mixes metres and square metres; this is the dimensionally
// consistent form, with w(0) = 1 so that sum_i w_i counts inliers.)
//
// Perturb x by delta = (d_p, d_theta) with the project's retraction x [+] delta =
// (t + d_p, R Exp(d_theta)) (geometry/lie.h). To first order, Exp(d_theta) = I + [d_theta]x and
// [d_theta]x p = -[p]x d_theta, so
//
//   r_i(x [+] delta) = R Exp(d_theta) p_i + t + d_p - q_i
//                   ~= r_i(x) + d_p - R [p_i]x d_theta,
//
// i.e. the 3x6 Jacobian is J_i = [ I_3 | -R [p_i]x ]. Freezing the weights at the current
// estimate (iteratively reweighted least squares) and minimising the quadratic model
// sum_i w_i |r_i + J_i delta|^2 gives the normal equations
//
//   H delta = -g,      H = sum_i w_i J_i^T J_i,      g = sum_i w_i J_i^T r_i,
//
// then x <- x [+] delta. Correspondences are searched again at every iteration: that is what
// lets ICP converge from an initial guess a metre off. H at the solution is the information
// that lidar_odometry.cpp turns into the motion covariance.
LinearSystem linearize(const std::vector<Eigen::Vector3d>& source, std::size_t begin,
                       std::size_t end, const VoxelHashMap& map, const Eigen::Matrix3d& R,
                       const Eigen::Vector3d& t, double max_distance2, double kernel2) {
  LinearSystem system;
  Eigen::Matrix<double, 3, 6> J;
  J.leftCols<3>().setIdentity();
  for (std::size_t i = begin; i < end; ++i) {
    const Eigen::Vector3d& p = source[i];
    const Eigen::Vector3d moved = R * p + t;
    Eigen::Vector3d target;
    double distance2 = 0.0;
    if (!map.nearest(moved, &target, &distance2, max_distance2)) continue;
    const Eigen::Vector3d residual = moved - target;
    const double root = kernel2 / (kernel2 + distance2);
    const double w = root * root;
    J.rightCols<3>() = -R * skew(p);
    system.H.noalias() += w * J.transpose() * J;
    system.g.noalias() += w * J.transpose() * residual;
    system.weighted_sse += w * distance2;
    system.weight_sum += w;
    ++system.count;
  }
  return system;
}

}  // namespace

Registration::Registration(const RegistrationConfig& config)
    : config_(config), arena_(std::make_unique<Arena>(config_.max_threads)) {}
Registration::~Registration() = default;
Registration::Registration(Registration&&) noexcept = default;
Registration& Registration::operator=(Registration&&) noexcept = default;

RegistrationResult Registration::align(const std::vector<Eigen::Vector3d>& source,
                                       const VoxelHashMap& map, const Pose3& initial_guess,
                                       double max_correspondence_distance,
                                       double kernel_scale) const {
  RegistrationResult result;
  result.pose = initial_guess;
  if (source.empty() || map.empty()) return result;
  const double max_distance2 = max_correspondence_distance * max_correspondence_distance;
  const double kernel2 = kernel_scale * kernel_scale;
  // The sum runs over chunks of kGrain points, split and joined in one fixed pattern
  // (parallel_deterministic_reduce), so that the pose is the same bytes on every run and for
  // any number of threads, one included. Below this many points per chunk the split costs more
  // than it saves.
  constexpr std::size_t kGrain = 512;

  Eigen::Matrix3d R = initial_guess.linear();
  Eigen::Vector3d t = initial_guess.translation();
  for (int iteration = 0; iteration < config_.max_iterations; ++iteration) {
    LinearSystem system;
    arena_->arena.execute([&] {
      system = tbb::parallel_deterministic_reduce(
          tbb::blocked_range<std::size_t>(0, source.size(), kGrain), LinearSystem{},
          [&](const tbb::blocked_range<std::size_t>& range, LinearSystem partial) {
            partial +=
                linearize(source, range.begin(), range.end(), map, R, t, max_distance2, kernel2);
            return partial;
          },
          [](LinearSystem a, const LinearSystem& b) { return a += b; });
    });
    result.iterations = iteration + 1;
    result.hessian = system.H;
    result.weighted_sse = system.weighted_sse;
    result.weight_sum = system.weight_sum;
    result.correspondences = system.count;
    // Fewer than 3 correspondences leave H singular whatever the geometry.
    if (system.count < 3) break;
    const Vector6d delta = system.H.ldlt().solve(-system.g);
    if (!delta.allFinite()) break;
    t += delta.head<3>();
    R = R * expSO3(delta.tail<3>());
    if (delta.norm() < config_.convergence_threshold) {
      result.converged = true;
      break;
    }
  }
  // Keep R exactly orthonormal after hundreds of products.
  result.pose = Pose3::Identity();
  result.pose.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  result.pose.translation() = t;
  return result;
}

}  // namespace pidloc::odometry
