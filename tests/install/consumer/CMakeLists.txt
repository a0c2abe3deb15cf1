# A project outside pidloc that takes only its factors: find_package must not ask for LibTorch,
# PCL, OpenCV or GDAL.
cmake_minimum_required(VERSION 3.18)
project(pidloc_consumer CXX)
find_package(pidloc REQUIRED COMPONENTS factors)
if(TARGET pidloc::io OR TARGET pidloc::sim)
  message(FATAL_ERROR "COMPONENTS factors loaded more than the factors")
endif()
# <pidloc/...> and nothing of LibTorch on the include path.
get_target_property(includes pidloc::factors INTERFACE_INCLUDE_DIRECTORIES)
if(includes MATCHES "torch")
  message(FATAL_ERROR "pidloc::factors puts LibTorch on the include path: ${includes}")
endif()
# snippet.cpp: docs/factors.md's Ceres snippet, written here by install_test.sh.
add_executable(consumer main.cpp snippet.cpp)
target_link_libraries(consumer PRIVATE pidloc::factors)
