# Training and single-frame evaluation of the PIDLoc network: frames from the cross-view KITTI
# layout, the losses, the trainer (single process or data-parallel) and the eval cascade.
# LibTorch and Gloo are private dependencies, as for pidloc::pidloc.
find_package(Torch REQUIRED)
find_package(Gloo REQUIRED)  # libgloo-dev: the headers of the Gloo that libtorch_cpu links
pidloc_add_component(training
  SOURCES
    frame_loader.cpp
    launch_environment.cpp
    trainer.cpp
    internal/data_parallel.cpp
    internal/losses.cpp
  PUBLIC_DEPS pidloc::pidloc pidloc::io pidloc::geometry
  PRIVATE_DEPS ${TORCH_LIBRARIES} gloo fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json)

# Data-parallel training (internal/data_parallel.cpp) goes through c10d, which Debian's
# libtorch_cpu contains; its Gloo headers come from libgloo-dev. NCCL is there only in a CUDA
# build of LibTorch, and only compiled where nccl.h is found too.
target_compile_definitions(pidloc_training PRIVATE USE_C10D_GLOO)
find_path(PIDLOC_NCCL_INCLUDE_DIR nccl.h)
if(TORCH_CUDA_LIBRARIES AND PIDLOC_NCCL_INCLUDE_DIR)
  target_compile_definitions(pidloc_training PRIVATE PIDLOC_WITH_NCCL USE_C10D_NCCL)
  target_include_directories(pidloc_training PRIVATE ${PIDLOC_NCCL_INCLUDE_DIR})
  message(STATUS "pidloc: data-parallel training with NCCL (CUDA LibTorch)")
else()
  message(STATUS "pidloc: data-parallel training with Gloo only (no CUDA LibTorch or no nccl.h)")
endif()
