file(GLOB HEXFLOW_METRICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hexflow_module(metrics SOURCES ${HEXFLOW_METRICS_SOURCES}
  PUBLIC HexFlow::mesh nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
