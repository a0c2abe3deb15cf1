# The synthetic world and its sensors, writing real KITTI layouts (Embree 3 for every ray).
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
pidloc_add_component(sim
  SOURCES
    drive_path.cpp
    ground_map.cpp
    kitti_rig.cpp
    previews.cpp
    procedural_route.cpp
    ray_scene.cpp
    sensors.cpp
    simulator.cpp
    world.cpp
    world_style.cpp
  PUBLIC_DEPS pidloc::io embree opencv_core
  PRIVATE_DEPS TBB::tbb fmt::fmt nlohmann_json::nlohmann_json opencv_imgproc opencv_imgcodecs)
