# Google Benchmark programs (bench/*_benchmark.cpp) and benchmark scripts (bench/*.sh).
function(pidloc_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE PIDLOC_SHARED_DATA="${PIDLOC_SHARED_DATA}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endfunction()

# A pose's marginal covariance in a user's problem, with and without a constant block listed.
if(TARGET pidloc::factors)
  pidloc_add_benchmark(marginal_covariance_benchmark SOURCES marginal_covariance_benchmark.cpp LIBS pidloc::factors)
endif()

# Back end: window-update timings, and the KITTI 00 fusion report (which reads KITTI
# through pidloc::io and shares its simulation with tests/backend/support).
if(TARGET pidloc::backend)
  pidloc_add_benchmark(smoother_benchmark SOURCES smoother_benchmark.cpp LIBS pidloc::backend)
endif()
if(TARGET pidloc::backend AND TARGET pidloc::io)
  pidloc_add_benchmark(kitti_fusion_report SOURCES kitti_fusion_report.cpp LIBS pidloc::backend pidloc::io)
  target_include_directories(kitti_fusion_report PRIVATE ${PROJECT_SOURCE_DIR}/tests/backend)
endif()

# LiDAR odometry: frames per second on real and synthetic scans, serial vs TBB, and
# the voxel-hash correspondence search against a nanoflann kd-tree.
if(TARGET pidloc::odometry)
  pidloc_add_benchmark(odometry_benchmark SOURCES odometry_benchmark.cpp LIBS pidloc::odometry pidloc::io)
endif()

# PIDLoc network: one frame's inference, all levels and iterations, CPU config.
if(TARGET pidloc::pidloc)
  find_package(Torch REQUIRED)
  pidloc_add_benchmark(pidloc_benchmark SOURCES pidloc_benchmark.cpp LIBS pidloc::training pidloc::pidloc pidloc::io ${TORCH_LIBRARIES})
  target_include_directories(pidloc_benchmark PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(pidloc_benchmark PRIVATE PIDLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Two maps of one drive compared tile by tile: a mosaic or a reprojected map against a reference.
if(TARGET pidloc::io)
  add_executable(compare_maps compare_maps.cpp)
  target_compile_options(compare_maps PRIVATE -Wall -Wextra)
  target_link_libraries(compare_maps PRIVATE pidloc::io fmt::fmt)
  set_target_properties(compare_maps PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endif()

# The main job: a satellite map with a gap for bench/run_report.sh.
if(TARGET pidloc::io)
  add_executable(blank_map_stretch blank_map_stretch.cpp)
  target_compile_options(blank_map_stretch PRIVATE -Wall -Wextra)
  target_link_libraries(blank_map_stretch PRIVATE pidloc::io opencv_imgproc)
  set_target_properties(blank_map_stretch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endif()
