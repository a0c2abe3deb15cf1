# Runs the real build/bin/pidloc, so the program must be built first.
pidloc_add_test(test_traj_eval_cli SOURCES traj_eval_cli_test.cpp LIBS pidloc::io nlohmann_json::nlohmann_json)
add_dependencies(test_traj_eval_cli pidloc)
pidloc_add_test(test_program_cli SOURCES program_cli_test.cpp)
add_dependencies(test_program_cli pidloc)
