# The installed CMake package, used by a project outside the tree.
add_test(NAME install.FactorsOnlyConsumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(install.FactorsOnlyConsumer PROPERTIES TIMEOUT 600)
