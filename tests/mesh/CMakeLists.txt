file(GLOB TEST_MESH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_mesh ${TEST_MESH_SOURCES} $<TARGET_OBJECTS:hexflow_catch_main>)
target_link_libraries(test_mesh PRIVATE HexFlow::mesh Catch2::Catch2 OpenMeshCore nlohmann_json::nlohmann_json)
target_compile_definitions(test_mesh PRIVATE HEXFLOW_DATA_DIR="${HEXFLOW_TEST_DATA}"
  HEXFLOW_EXE="$<TARGET_FILE:hexflow>")
add_dependencies(test_mesh hexflow)
catch_discover_tests(test_mesh)
