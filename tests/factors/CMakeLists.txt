pidloc_add_test(test_factors
  SOURCES
    pose_manifold_test.cpp
    noise_model_test.cpp
    add_factor_test.cpp
    graph_helpers_test.cpp
    chi_square_test.cpp
    pose_factors_test.cpp
    marginalization_prior_test.cpp
    gtsam_tangent_test.cpp
    docs/docs_test.cpp
    docs/ceres_example.cpp
    docs/unary_factor_example.cpp
  LIBS pidloc::factors)

# The GTSAM adapter itself, wherever GTSAM is installed (4.2 or 4.3; Debian 12 has neither).
find_package(GTSAM QUIET)
if(GTSAM_FOUND)
  pidloc_add_test(test_gtsam_adapter SOURCES gtsam_adapter_test.cpp docs/gtsam_example.cpp
    LIBS pidloc::factors gtsam)
else()
  message(STATUS "pidloc: GTSAM not found, skipping tests/factors/gtsam_adapter_test.cpp and "
    "docs/gtsam_example.cpp (docs_test.cpp still checks the example's printed copy)")
endif()
