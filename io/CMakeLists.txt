# Dataset readers and writers: KITTI raw and odometry layouts, trajectories, calibration,
# geodesy, the cross-view satellite layout and GeoTIFF maps, configuration.
pidloc_add_component(io
  SOURCES
    atomic_file.cpp
    config_reader.cpp
    cross_view.cpp
    data_error.cpp
    geodesy.cpp
    image.cpp
    key_value_file.cpp
    kitti_calibration.cpp
    kitti_sequences.cpp
    oxts.cpp
    point_cloud.cpp
    process_memory.cpp
    progress_bar.cpp
    satellite_map.cpp
    satmap_mosaic.cpp
    map_agreement.cpp
    elevation_map.cpp
    geotiff.cpp
    sequence.cpp
    text.cpp
    timestamps.cpp
    trajectory.cpp
  PUBLIC_DEPS pidloc::geometry opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE_DEPS fmt::fmt spdlog::spdlog yaml-cpp GDAL::GDAL ${GeographicLib_LIBRARIES})
target_include_directories(pidloc_io PRIVATE ${GeographicLib_INCLUDE_DIRS})
