# The back end needs only the factors; the simulated KITTI fusion reads its drives through io.
pidloc_add_test(test_backend
  SOURCES
    pose_propagation_test.cpp
    g2o_writer_test.cpp
    g2o_round_trip_test.cpp
    sliding_window_smoother_test.cpp
    keyframe_smoother_test.cpp
    docs/g2o_example.cpp
    docs/sliding_window_example.cpp
  LIBS pidloc::backend)
if(TARGET pidloc::io)
  pidloc_add_test(test_backend_fusion
    SOURCES
      batch_optimizer_test.cpp
      kitti_fusion_test.cpp
    LIBS pidloc::backend pidloc::io)
endif()
