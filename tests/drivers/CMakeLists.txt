file(GLOB TEST_DRIVERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# drivers/html.cpp is tested directly (the SVG histograms of compare).
add_executable(test_drivers ${TEST_DRIVERS_SOURCES} ${PROJECT_SOURCE_DIR}/drivers/html.cpp
  $<TARGET_OBJECTS:hexflow_catch_main>)
target_link_libraries(test_drivers PRIVATE HexFlow::mesh HexFlow::metrics Catch2::Catch2
  nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(test_drivers PRIVATE HEXFLOW_DATA_DIR="${HEXFLOW_TEST_DATA}"
  HEXFLOW_EXE="$<TARGET_FILE:hexflow>")
add_dependencies(test_drivers hexflow)
catch_discover_tests(test_drivers)
