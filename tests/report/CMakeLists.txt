file(GLOB TEST_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_report ${TEST_REPORT_SOURCES} $<TARGET_OBJECTS:hexflow_catch_main>)
target_link_libraries(test_report PRIVATE HexFlow::report HexFlow::mesh Catch2::Catch2)
catch_discover_tests(test_report)
