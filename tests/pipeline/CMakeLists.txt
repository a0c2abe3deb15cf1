# `pidloc run`'s loop: real simulated drives, real GeoTIFFs, a real (untrained) PIDLoc
# network with a covariance head, real Ceres solves.
pidloc_add_test(test_pipeline
  SOURCES
    fix_error_model_test.cpp
    fusion_test.cpp
    gravity_estimator_test.cpp
    hypothesis_grid_test.cpp
    measurement_source_test.cpp
    odometry_check_test.cpp
    relocalization_test.cpp
    run_cli_test.cpp
    run_map_frame_test.cpp
    mosaic_cli_test.cpp
    run_initial_pose_test.cpp
    run_report_test.cpp
  LIBS pidloc::pipeline pidloc::sim pidloc::io nlohmann_json::nlohmann_json opencv_imgcodecs)
add_dependencies(test_pipeline pidloc)
# The kidnapped-start test runs `pidloc run`'s own default tracker and wide model.
target_compile_definitions(test_pipeline PRIVATE
  PIDLOC_DEFAULT_MODEL="${PIDLOC_DEFAULT_MODEL}"
  PIDLOC_DEFAULT_RELOCALIZATION_MODEL="${PIDLOC_DEFAULT_RELOCALIZATION_MODEL}")
