# pidloc::pipeline: `pidloc run`'s loop, wiring odometry, the measurement sources (PIDLoc's
# tracker and search, gravity, height) and the smoother, and its report.
pidloc_add_component(pipeline
  SOURCES
    cross_view_fusion.cpp
    fix_error_model.cpp
    fusion_config.cpp
    gravity_estimator.cpp
    gravity_source.cpp
    height_source.cpp
    hypothesis_grid.cpp
    map_localizer.cpp
    map_plot.cpp
    odometry_check.cpp
    relocalization.cpp
    run_evaluation.cpp
    run_output.cpp
    run_report.cpp
    search_source.cpp
    tracker_source.cpp
  PUBLIC_DEPS pidloc::backend pidloc::odometry pidloc::pidloc pidloc::eval pidloc::io
    nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt spdlog::spdlog)
