pidloc_add_test(test_geometry SOURCES pose_test.cpp lie_test.cpp LIBS pidloc::geometry)
