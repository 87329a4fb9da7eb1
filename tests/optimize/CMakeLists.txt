file(GLOB TEST_OPTIMIZE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_optimize ${TEST_OPTIMIZE_SOURCES} $<TARGET_OBJECTS:hexflow_catch_main>)
target_link_libraries(test_optimize PRIVATE HexFlow::improve HexFlow::optimize HexFlow::metrics HexFlow::mesh
  Ceres::ceres Catch2::Catch2)
target_compile_definitions(test_optimize PRIVATE HEXFLOW_DATA_DIR="${HEXFLOW_TEST_DATA}"
  HEXFLOW_EXE="$<TARGET_FILE:hexflow>")
add_dependencies(test_optimize hexflow)
catch_discover_tests(test_optimize)
