# The combined pipeline (flow, then optimisation where still bad, selection, final smart pass):
# the library target HexFlow::improve, above flow and optimize.
file(GLOB HEXFLOW_IMPROVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hexflow_module(improve SOURCES ${HEXFLOW_IMPROVE_SOURCES}
  PUBLIC HexFlow::mesh HexFlow::metrics HexFlow::flow HexFlow::optimize)
