file(GLOB TEST_FLOW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_flow ${TEST_FLOW_SOURCES} $<TARGET_OBJECTS:hexflow_catch_main>)
target_link_libraries(test_flow PRIVATE HexFlow::flow HexFlow::metrics HexFlow::mesh Catch2::Catch2)
target_compile_definitions(test_flow PRIVATE HEXFLOW_DATA_DIR="${HEXFLOW_TEST_DATA}"
  HEXFLOW_EXE="$<TARGET_FILE:hexflow>")
catch_discover_tests(test_flow)
add_dependencies(test_flow hexflow)
