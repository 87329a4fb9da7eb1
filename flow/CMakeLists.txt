file(GLOB HEXFLOW_FLOW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hexflow_module(flow SOURCES ${HEXFLOW_FLOW_SOURCES}
  PUBLIC HexFlow::mesh HexFlow::metrics nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
