// A project outside pidloc that uses only the installed factors, as docs/factors.md shows:
// a 200-pose drive, odometry with a slow heading drift, and a PIDLoc-like fix every 5 poses of
// which 10 % are gross outliers (15-40 m off). Each fix is added with addFactor and a robust
// noise model and nothing else; the fused x-y ATE with the outliers must stay within 1.5x the
// ATE without them. The docs' Ceres example is compiled in beside it (snippet.cpp, extracted
// from docs/factors.md by install_test.sh) and must move the pose towards its fix.
#include <ceres/ceres.h>
#include <pidloc/factors/absolute_pose_factor.h>
#include <pidloc/factors/add_factor.h>
#include <pidloc/factors/pose_manifold.h>
#include <pidloc/factors/prior_factor.h>
#include <pidloc/factors/relative_pose_factor.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

pidloc::Pose3 fuseOdometryAndFix(const pidloc::Pose3& odometry,
                                 const pidloc::Matrix6d& odometry_covariance,
                                 const pidloc::Pose2& fix, const Eigen::Matrix3d& fix_covariance);

namespace {
using namespace pidloc;

constexpr int kPoses = 200;

struct Drive {
  std::vector<Pose3> truth, odometry;  // odometry: T_{i-1}^-1 T_i as measured
  std::vector<std::pair<int, Pose2>> fixes;
};

Drive makeDrive(bool outliers) {
  std::mt19937 rng(7);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Drive d;
  for (int i = 0; i < kPoses; ++i) {
    const double s = 2.0 * i;
    const double y = 15.0 * std::sin(s / 60.0);
    const double yaw = std::atan2(15.0 / 60.0 * std::cos(s / 60.0), 1.0);
    d.truth.push_back(toPose3({s, y, yaw}));
  }
  for (int i = 1; i < kPoses; ++i) {
    // 2 cm / 0.3 deg noise and a 0.1 deg bias per step: odometry drifts metres over 400 m.
    const Pose3 motion = d.truth[i - 1].inverse() * d.truth[i];
    const Pose2 noise{0.02 * unit(rng), 0.02 * unit(rng), (0.3 * unit(rng) + 0.1) * M_PI / 180.0};
    d.odometry.push_back(motion * toPose3(noise));
  }
  for (int i = 0; i < kPoses; i += 5) {
    const Pose2 t = toPose2(d.truth[i]);
    Pose2 fix{t.x + 1.0 * unit(rng), t.y + 1.0 * unit(rng), t.yaw + 1.0 * M_PI / 180 * unit(rng)};
    const double gross = 15.0 + 25.0 * uniform(rng), angle = 2.0 * M_PI * uniform(rng);
    if (outliers && uniform(rng) < 0.1) {
      fix.x += gross * std::cos(angle);
      fix.y += gross * std::sin(angle);
    }
    d.fixes.emplace_back(i, fix);
  }
  return d;
}

double fusedAte(const Drive& d) {
  std::vector<std::array<double, kPoseAmbientSize>> x(kPoses);
  Pose3 chained = d.truth.front();
  poseToParameters(chained, x[0].data());
  for (int i = 1; i < kPoses; ++i) {
    chained = chained * d.odometry[i - 1];
    poseToParameters(chained, x[i].data());
  }
  ceres::Problem problem;
  for (auto& block : x) problem.AddParameterBlock(block.data(), kPoseAmbientSize, new PoseManifold);
  Vector6d prior_sigma;
  prior_sigma << 0.5, 0.5, 0.1, 0.01, 0.01, 0.02;
  addFactor(&problem,
            std::make_unique<PriorFactor>(d.truth.front(),
                                          Matrix6d(prior_sigma.cwiseAbs2().asDiagonal())),
            x[0].data());
  Vector6d odometry_sigma;
  odometry_sigma << 0.02, 0.02, 0.02, 0.005, 0.005, 0.3 * M_PI / 180.0;
  const Matrix6d odometry_covariance = odometry_sigma.cwiseAbs2().asDiagonal();
  for (int i = 1; i < kPoses; ++i) {
    addFactor(&problem,
              std::make_unique<RelativePoseFactor>(d.odometry[i - 1], odometry_covariance),
              x[i - 1].data(), x[i].data());
  }
  const Eigen::Matrix3d fix_covariance =
      Eigen::Vector3d(1.0, 1.0, std::pow(M_PI / 180.0, 2)).asDiagonal();
  for (const auto& [i, fix] : d.fixes) {
    addFactor(&problem,
              std::make_unique<AbsolutePoseFactor>(
                  fix, RobustNoise<3>(GaussianNoise3::fromCovariance(fix_covariance),
                                      MEstimator::cauchy())),
              x[i].data());
  }
  ceres::Solver::Options options;
  options.max_num_iterations = 100;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  double sum = 0.0;
  for (int i = 0; i < kPoses; ++i) {
    sum += (poseFromParameters(x[i].data()).translation() - d.truth[i].translation())
               .head<2>()
               .squaredNorm();
  }
  return std::sqrt(sum / kPoses);
}
}  // namespace

int main() {
  using namespace pidloc;
  const double clean = fusedAte(makeDrive(false)), dirty = fusedAte(makeDrive(true));
  std::printf("fused x-y ATE: %.3f m without outliers, %.3f m with 10 %% gross outliers\n", clean,
              dirty);
  Vector6d sigma;
  sigma << 0.02, 0.02, 0.02, 0.005, 0.005, 0.005;
  // The docs' example: a fix 0.22 m from the odometry's pose, well inside the gate, pulls it.
  const Pose3 fused =
      fuseOdometryAndFix(toPose3({1.0, 0.0, 0.0}), Matrix6d(sigma.cwiseAbs2().asDiagonal()),
                         {1.2, 0.1, 0.02}, Eigen::Vector3d(0.25, 0.25, 0.001).asDiagonal());
  const bool example_fused = fused.translation().x() > 1.0 && fused.translation().y() > 0.0;
  return dirty <= 1.5 * clean && clean < 1.0 && example_fused ? 0 : 1;
}
