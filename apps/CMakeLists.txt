# The pidloc program (build/bin/pidloc): main.cpp plus one file per subcommand.
add_executable(pidloc
  main.cpp
  odometry.cpp
  simulate.cpp
  traj_eval.cpp
  train.cpp
  eval.cpp
  run.cpp
  mosaic.cpp)
target_compile_options(pidloc PRIVATE -Wall -Wextra)
target_include_directories(pidloc PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(pidloc PRIVATE pidloc::io pidloc::eval pidloc::odometry pidloc::sim pidloc::pidloc pidloc::training pidloc::pipeline CLI11::CLI11 spdlog::spdlog)
# Where `pidloc simulate` finds a real KITTI trajectory when none is given.
target_compile_definitions(pidloc PRIVATE
  PIDLOC_DEFAULT_TRAJECTORY="${PIDLOC_SHARED_DATA}/kitti_odometry_gt/poses/00.txt"
  # The PIDLoc tracker `pidloc run` uses when neither --model nor localization.model names one:
  # the yaw tracker, which meets every held-out tracker target and is not worse in the loop
  # (models/README.md).
  PIDLOC_DEFAULT_MODEL="${PIDLOC_DEFAULT_MODEL}"
  # The wide single-frame model that searches while the tracker has lost lock: the PID model the
  # loop's figures were measured with (models/README.md), until a newer one is checked there.
  PIDLOC_DEFAULT_RELOCALIZATION_MODEL="${PIDLOC_DEFAULT_RELOCALIZATION_MODEL}")
install(TARGETS pidloc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
