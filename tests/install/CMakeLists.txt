# The installed package (cmake --install into a prefix inside the build tree), as a downstream
# project sees it. install.prefix installs; the other tests use that prefix (fixture).
set(HEXFLOW_TEST_PREFIX ${CMAKE_CURRENT_BINARY_DIR}/prefix)
add_test(NAME install.prefix
  COMMAND bash -c "rm -rf \"$1\" && cmake --install \"$2\" --prefix \"$1\" >/dev/null"
    install ${HEXFLOW_TEST_PREFIX} ${PROJECT_BINARY_DIR})
set_tests_properties(install.prefix PROPERTIES FIXTURES_SETUP hexflow_installed RUN_SERIAL TRUE)

# No installed header reaches Ceres, OpenMesh, CLI11 or nlohmann/json (the reports are typed;
# their JSON lives in report/, which is not installed), or a header that is not installed.
add_test(NAME install.no_installed_header_includes_ceres_openmesh_cli11_nlohmann
  COMMAND ${CMAKE_COMMAND} -DPREFIX=${HEXFLOW_TEST_PREFIX} "-DINTERNAL=${HEXFLOW_INTERNAL_HEADERS}"
    -DALLOW_NLOHMANN=OFF -P ${CMAKE_CURRENT_SOURCE_DIR}/check_installed_headers.cmake)
set_tests_properties(install.no_installed_header_includes_ceres_openmesh_cli11_nlohmann PROPERTIES
  FIXTURES_REQUIRED hexflow_installed)

# A downstream project: every installed header compiles alone, and a 30-line program that reads,
# improves with run_pipeline (default PipelineOptions) and writes gives the same bytes as
# `hexflow improve IN OUT`.
add_test(NAME install.consumer_pipeline_output_equals_cli_bit_for_bit
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh ${HEXFLOW_TEST_PREFIX}
    ${PROJECT_SOURCE_DIR} ${HEXFLOW_TEST_DATA}/hex_5_tangled.vtk ${PROJECT_VERSION})
set_tests_properties(install.consumer_pipeline_output_equals_cli_bit_for_bit PROPERTIES
  FIXTURES_REQUIRED hexflow_installed TIMEOUT 900 RUN_SERIAL TRUE)
