pidloc_add_test(test_eval
  SOURCES
    trajectory_alignment_test.cpp
    trajectory_association_test.cpp
    trajectory_metrics_test.cpp
    kitti_odometry_metrics_test.cpp
    trajectory_evaluation_test.cpp
    trajectory_plots_test.cpp
  LIBS pidloc::eval opencv_imgproc opencv_imgcodecs)
