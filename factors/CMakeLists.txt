# pidloc::factors: cost functions, GTSAM-style factor API, pose manifold, noise models and the
# marginalization prior. Eigen and Ceres only, so that another project can take it alone.
pidloc_add_component(factors
  SOURCES
    pose_manifold.cpp
    gaussian_noise.cpp
    m_estimator.cpp
    chi_square.cpp
    absolute_pose_factor.cpp
    gravity_factor.cpp
    height_factor.cpp
    relative_pose_factor.cpp
    prior_factor.cpp
    marginalization_prior.cpp
    marginal_covariance.cpp
  PUBLIC_DEPS pidloc::geometry Ceres::ceres)
