# pidloc::pipeline: `pidloc run`'s loop, wiring odometry, PIDLoc and the smoother.
pidloc_add_component(pipeline
  SOURCES
    cross_view_fusion.cpp
    fix_error_model.cpp
    gravity_estimator.cpp
    hypothesis_grid.cpp
    fusion_config.cpp
    map_plot.cpp
    odometry_check.cpp
    relocalization.cpp
    run_evaluation.cpp
    run_report.cpp
  PUBLIC_DEPS pidloc::backend pidloc::odometry pidloc::pidloc pidloc::eval pidloc::io
    nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt)
