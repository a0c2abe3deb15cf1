# Runs the real build/bin/pidloc, so the program must be built first.
pidloc_add_test(test_traj_eval_cli SOURCES traj_eval_cli_test.cpp LIBS pidloc::io nlohmann_json::nlohmann_json)
add_dependencies(test_traj_eval_cli pidloc)
pidloc_add_test(test_program_cli SOURCES program_cli_test.cpp)
add_dependencies(test_program_cli pidloc)
# docs/real-data.md's walkthrough, every command in order, on stand-in drives in the real layouts.
add_test(NAME real_data_walkthrough
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/walk_real_data.sh $<TARGET_FILE:pidloc>
          ${PROJECT_BINARY_DIR}/test_data/real_data_walkthrough)
set_tests_properties(real_data_walkthrough PROPERTIES TIMEOUT 900)
