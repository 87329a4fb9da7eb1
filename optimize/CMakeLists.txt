file(GLOB HEXFLOW_OPTIMIZE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hexflow_module(optimize SOURCES ${HEXFLOW_OPTIMIZE_SOURCES}
  PUBLIC HexFlow::mesh HexFlow::metrics nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
  PRIVATE Ceres::ceres)
