pidloc_add_test(test_odometry
  SOURCES
    adaptive_threshold_test.cpp
    lidar_odometry_test.cpp
    localizability_test.cpp
    odometry_output_test.cpp
    preprocessing_test.cpp
    registration_test.cpp
    voxel_hash_map_test.cpp
  LIBS pidloc::odometry pidloc::io)
# Runs the real build/bin/pidloc, so the program must be built first.
pidloc_add_test(test_odometry_cli SOURCES odometry_cli_test.cpp LIBS pidloc::odometry pidloc::io)
add_dependencies(test_odometry_cli pidloc)
