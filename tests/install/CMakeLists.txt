# `cmake --install` gives a package that a downstream project finds with find_package(HexFlow).
add_test(NAME install.downstream_project_links_hexflow
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install.downstream_project_links_hexflow PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
