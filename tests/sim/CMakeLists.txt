pidloc_add_test(test_sim
  SOURCES
    sensor_consistency_test.cpp
    simulator_output_test.cpp
  LIBS pidloc::sim pidloc::io opencv_imgcodecs)
add_dependencies(test_sim pidloc)
