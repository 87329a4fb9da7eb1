file(GLOB TEST_METRICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_metrics ${TEST_METRICS_SOURCES} $<TARGET_OBJECTS:hexflow_catch_main>)
target_link_libraries(test_metrics PRIVATE HexFlow::metrics HexFlow::mesh Catch2::Catch2 OpenMP::OpenMP_CXX)
target_compile_definitions(test_metrics PRIVATE HEXFLOW_DATA_DIR="${HEXFLOW_TEST_DATA}"
  HEXFLOW_EXE="$<TARGET_FILE:hexflow>")
add_dependencies(test_metrics hexflow)
catch_discover_tests(test_metrics)
