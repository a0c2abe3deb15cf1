# PIDLoc network. The network tests include frontend/pidloc/internal headers and so
# need LibTorch themselves; the data and metrics tests use only the public headers.
find_package(Torch REQUIRED)
pidloc_add_test(test_pidloc
  SOURCES
    config_test.cpp
    frame_loader_test.cpp
    metrics_test.cpp
    paper_config_test.cpp
    network_test.cpp
    refinement_test.cpp
    shipped_models_test.cpp
    start_search_test.cpp
    trainer_test.cpp
  LIBS pidloc::training pidloc::pidloc pidloc::io pidloc::sim ${TORCH_LIBRARIES})

# Runs the real build/bin/pidloc, so the program must be built first.
pidloc_add_test(test_pidloc_cli SOURCES pidloc_cli_test.cpp data_parallel_test.cpp
  LIBS pidloc::training pidloc::pidloc pidloc::io nlohmann_json::nlohmann_json ${TORCH_LIBRARIES})
add_dependencies(test_pidloc_cli pidloc)
