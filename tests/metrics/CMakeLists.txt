file(GLOB TEST_METRICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_metrics ${TEST_METRICS_SOURCES} $<TARGET_OBJECTS:hexflow_catch_main>)
target_link_libraries(test_metrics PRIVATE HexFlow::metrics HexFlow::mesh Catch2::Catch2 OpenMP::OpenMP_CXX)
target_compile_definitions(test_metrics PRIVATE HEXFLOW_DATA_DIR="${HEXFLOW_TEST_DATA}"
  HEXFLOW_EXE="$<TARGET_FILE:hexflow>")
add_dependencies(test_metrics hexflow)
catch_discover_tests(test_metrics)
# `quality --worst` lists the ids that sorting VTK's vtkMeshQuality scaled Jacobian gives.
add_test(NAME metrics.quality_worst_10_ids_match_vtk_mesh_quality
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/vtk_worst_check.py $<TARGET_FILE:hexflow>
          ${HEXFLOW_TEST_DATA}/molecule.vtk 10)
