# The PIDLoc network (LibTorch): features, PID branches, SPE pose head, training, inference.
# LibTorch is a private dependency: public headers never include torch, so users of
# pidloc::pidloc compile without it.
find_package(Torch REQUIRED)
pidloc_add_component(pidloc
  SOURCES
    frame_loader.cpp
    localization_metrics.cpp
    refinement.cpp
    localizer.cpp
    pidloc_config.cpp
    trainer.cpp
    internal/checkpoint.cpp
    internal/network.cpp
  PUBLIC_DEPS pidloc::io pidloc::geometry
  PRIVATE_DEPS ${TORCH_LIBRARIES} fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json)
