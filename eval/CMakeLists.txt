# Trajectory metrics (alignment, APE, RPE, KITTI devkit segment errors), their reports
# (JSON, Markdown, CSV) and plots (PNG through OpenCV).
pidloc_add_component(eval
  SOURCES
    trajectory_alignment.cpp
    trajectory_association.cpp
    error_statistics.cpp
    trajectory_metrics.cpp
    kitti_odometry_metrics.cpp
    trajectory_evaluation.cpp
    trajectory_report.cpp
    batch_list.cpp
    plot_canvas.cpp
    trajectory_plots.cpp
  PUBLIC_DEPS pidloc::io pidloc::geometry nlohmann_json::nlohmann_json opencv_core
  PRIVATE_DEPS fmt::fmt opencv_imgproc opencv_imgcodecs)
