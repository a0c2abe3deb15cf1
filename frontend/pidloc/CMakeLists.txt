# The PIDLoc network at run time (LibTorch): the frame, the features, the P, I and D branches,
# the SPE pose head, the covariance head and the start search, loaded from a checkpoint.
# Training is frontend/training's, so the main job links neither the trainer nor Gloo.
# LibTorch is a private dependency: public headers never include torch, so users of
# pidloc::pidloc compile without it.
find_package(Torch REQUIRED)
pidloc_add_component(pidloc
  SOURCES
    frame.cpp
    localization_metrics.cpp
    localizer.cpp
    pidloc_config.cpp
    refinement.cpp
    start_search.cpp
    internal/checkpoint.cpp
    internal/frame_batch.cpp
    internal/heads.cpp
    internal/network.cpp
    internal/projection.cpp
    internal/unet.cpp
  PUBLIC_DEPS pidloc::io pidloc::geometry
  PRIVATE_DEPS ${TORCH_LIBRARIES} fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json)
