# LiDAR odometry (KISS-ICP family): scan -> relative SE(3) motion + 6x6 covariance + flags.
find_package(TBB REQUIRED)
pidloc_add_component(odometry
  SOURCES
    adaptive_threshold.cpp
    deskew.cpp
    lidar_odometry.cpp
    odometry_config.cpp
    odometry_output.cpp
    preprocessing.cpp
    registration.cpp
    voxel_grid.cpp
    voxel_hash_map.cpp
    localizability.cpp
  PUBLIC_DEPS pidloc::io pidloc::geometry
  PRIVATE_DEPS TBB::tbb)
