# pidloc_add_test(NAME SOURCES ... LIBS ...): one GoogleTest binary, registered with ctest.
# Tests find the real KITTI files through PIDLOC_SHARED_DATA (../shared/data beside the repo).
include(GoogleTest)
function(pidloc_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_compile_definitions(${name} PRIVATE
    PIDLOC_SHARED_DATA="${PIDLOC_SHARED_DATA}"
    PIDLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PIDLOC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})  # tests/support/*.h
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
endfunction()

# Every folder with code has its suite here.
foreach(dir geometry factors io odometry sim backend eval apps pidloc pipeline install)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    if(dir STREQUAL "geometry" OR dir STREQUAL "factors" OR dir STREQUAL "backend" OR PIDLOC_BUILD_APPS)
      add_subdirectory(${dir})
    endif()
  endif()
endforeach()
