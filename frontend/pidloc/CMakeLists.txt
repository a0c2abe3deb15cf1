# The PIDLoc network (LibTorch): features, PID branches, SPE pose head, training, inference.
# LibTorch is a private dependency: public headers never include torch, so users of
# pidloc::pidloc compile without it.
find_package(Torch REQUIRED)
find_package(Gloo REQUIRED)  # libgloo-dev: the headers of the Gloo that libtorch_cpu links
pidloc_add_component(pidloc
  SOURCES
    frame_loader.cpp
    launch_environment.cpp
    localization_metrics.cpp
    refinement.cpp
    start_search.cpp
    localizer.cpp
    pidloc_config.cpp
    trainer.cpp
    internal/checkpoint.cpp
    internal/data_parallel.cpp
    internal/frame_batch.cpp
    internal/heads.cpp
    internal/losses.cpp
    internal/network.cpp
    internal/projection.cpp
    internal/unet.cpp
  PUBLIC_DEPS pidloc::io pidloc::geometry
  PRIVATE_DEPS ${TORCH_LIBRARIES} gloo fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json)

# Data-parallel training (internal/data_parallel.cpp) goes through c10d, which Debian's
# libtorch_cpu contains; its Gloo headers come from libgloo-dev. NCCL is there only in a CUDA
# build of LibTorch, and only compiled where nccl.h is found too.
target_compile_definitions(pidloc_pidloc PRIVATE USE_C10D_GLOO)
find_path(PIDLOC_NCCL_INCLUDE_DIR nccl.h)
if(TORCH_CUDA_LIBRARIES AND PIDLOC_NCCL_INCLUDE_DIR)
  target_compile_definitions(pidloc_pidloc PRIVATE PIDLOC_WITH_NCCL USE_C10D_NCCL)
  target_include_directories(pidloc_pidloc PRIVATE ${PIDLOC_NCCL_INCLUDE_DIR})
  message(STATUS "pidloc: data-parallel training with NCCL (CUDA LibTorch)")
else()
  message(STATUS "pidloc: data-parallel training with Gloo only (no CUDA LibTorch or no nccl.h)")
endif()
