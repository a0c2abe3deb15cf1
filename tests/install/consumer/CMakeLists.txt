# A project outside pidloc that takes only its factors: find_package must not ask for LibTorch,
# PCL, OpenCV or GDAL.
cmake_minimum_required(VERSION 3.18)
project(pidloc_consumer CXX)
find_package(pidloc REQUIRED COMPONENTS factors)
if(TARGET pidloc::io OR TARGET pidloc::sim)
  message(FATAL_ERROR "COMPONENTS factors loaded more than the factors")
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE pidloc::factors)
