# pidloc: PIDLoc cross-view localization as a SLAM factor.
# C is enabled on purpose: PCL's CMake config pulls VTK, whose MPI::MPI_C target needs it.
cmake_minimum_required(VERSION 3.18)
project(pidloc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PIDLOC_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PIDLOC_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(PIDLOC_BUILD_APPS "Build the pidloc program and every library it needs" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# Real KITTI files used by tests and benchmarks (../shared/data beside the repository).
set(PIDLOC_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Real KITTI files for tests")
# The shipped models `pidloc run` uses when neither --model nor its config names one
# (apps/CMakeLists.txt says why these); the pipeline tests that run the shipped models read the
# same two, so changing a default is one edit here.
set(PIDLOC_DEFAULT_MODEL "${PROJECT_SOURCE_DIR}/models/pidloc_cpu_track_yaw.pt")
set(PIDLOC_DEFAULT_RELOCALIZATION_MODEL "${PROJECT_SOURCE_DIR}/models/pidloc_cpu_wide.pt")
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake /usr/share/cmake/geographiclib)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(cmake/PidlocComponent.cmake)

# Every header is spelled <pidloc/FOLDER/...>, inside the tree as once installed (Ceres'
# <ceres/...>, KISS-ICP's <kiss_icp/core/...>), so a user's own geometry/pose.h cannot shadow
# ours. In the build tree, include/pidloc/FOLDER links to each source folder: one link per
# folder rather than one to the source root, which would put the build folder inside itself.
set(PIDLOC_BUILD_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${PIDLOC_BUILD_INCLUDE_DIR}/pidloc)
foreach(dir geometry factors gtsam backend io frontend eval sim pipeline)
  if(NOT EXISTS ${PIDLOC_BUILD_INCLUDE_DIR}/pidloc/${dir})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${dir} ${PIDLOC_BUILD_INCLUDE_DIR}/pidloc/${dir} SYMBOLIC)
  endif()
endforeach()

# The only dependencies of the geometry and factors components: another project can take
# pidloc::factors without LibTorch, PCL, OpenCV or GDAL.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)

# Each folder is one library target (see cmake/PidlocComponent.cmake).
add_subdirectory(geometry)
foreach(dir factors backend)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(PIDLOC_BUILD_APPS)
  find_package(yaml-cpp REQUIRED)
  find_package(spdlog REQUIRED)
  find_package(fmt REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  find_package(GDAL CONFIG REQUIRED)
  find_package(GeographicLib REQUIRED)
  find_package(CLI11 REQUIRED)
  add_subdirectory(io)
  add_subdirectory(frontend/odometry)
  add_subdirectory(frontend/pidloc)
  add_subdirectory(frontend/training)
  add_subdirectory(sim)
  if(EXISTS ${PROJECT_SOURCE_DIR}/eval/CMakeLists.txt)
    add_subdirectory(eval)
  endif()
  add_subdirectory(pipeline)
  add_subdirectory(apps)
endif()

if(PIDLOC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
# Benchmarks build whenever Google Benchmark is found; io-dependent ones check TARGET pidloc::io.
if(PIDLOC_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()

# The GTSAM adapters: headers only (gtsam/absolute_pose_factor.h needs GTSAM, tangent.h only
# geometry), installed with the factors as <pidloc/gtsam/...>.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/gtsam/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pidloc/gtsam
  FILES_MATCHING PATTERN "*.h")

# Installable package: find_package(pidloc [COMPONENTS geometry factors ...]).
configure_package_config_file(cmake/pidlocConfig.cmake.in
  ${PROJECT_BINARY_DIR}/pidlocConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pidloc)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/pidlocConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/pidlocConfig.cmake ${PROJECT_BINARY_DIR}/pidlocConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pidloc)
