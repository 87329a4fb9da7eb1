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
# index.html of `compare` rendered in headless Chromium: a screenshot of the expected size that
# is not blank, and no error from the page (label interop by its name; skipped without chromium).
add_test(NAME drivers.html_report_renders_in_chromium
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/html_screenshot_check.py $<TARGET_FILE:hexflow>
          ${HEXFLOW_TEST_DATA}/single_hex.vtk ${CMAKE_CURRENT_BINARY_DIR}/html_screenshot)
set_tests_properties(drivers.html_report_renders_in_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
