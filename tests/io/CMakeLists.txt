pidloc_add_test(test_io
  SOURCES
    atomic_file_test.cpp
    calibration_test.cpp
    config_reader_test.cpp
    cross_view_test.cpp
    geodesy_test.cpp
    image_test.cpp
    oxts_test.cpp
    point_cloud_test.cpp
    process_memory_test.cpp
    progress_bar_test.cpp
    satellite_map_test.cpp
    elevation_map_test.cpp
    map_frame_test.cpp
    sequence_test.cpp
    trajectory_test.cpp
  LIBS pidloc::io opencv_imgcodecs GDAL::GDAL)
