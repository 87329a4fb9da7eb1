file(GLOB TEST_DRIVERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_drivers ${TEST_DRIVERS_SOURCES} $<TARGET_OBJECTS:hexflow_catch_main>)
target_link_libraries(test_drivers PRIVATE HexFlow::mesh Catch2::Catch2 nlohmann_json::nlohmann_json)
target_compile_definitions(test_drivers PRIVATE HEXFLOW_DATA_DIR="${HEXFLOW_TEST_DATA}"
  HEXFLOW_EXE="$<TARGET_FILE:hexflow>")
add_dependencies(test_drivers hexflow)
catch_discover_tests(test_drivers)
