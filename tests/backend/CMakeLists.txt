pidloc_add_test(test_backend
  SOURCES
    pose_propagation_test.cpp
    g2o_writer_test.cpp
    g2o_round_trip_test.cpp
    batch_optimizer_test.cpp
    sliding_window_smoother_test.cpp
    keyframe_smoother_test.cpp
    kitti_fusion_test.cpp
  LIBS pidloc::backend pidloc::io)
