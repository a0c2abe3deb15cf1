pidloc_add_test(test_factors
  SOURCES
    pose_manifold_test.cpp
    noise_model_test.cpp
    add_factor_test.cpp
    graph_helpers_test.cpp
    chi_square_test.cpp
    pose_factors_test.cpp
    marginalization_prior_test.cpp
  LIBS pidloc::factors)
