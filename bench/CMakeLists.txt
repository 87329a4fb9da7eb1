# One program per measured job (bench_<name>.cpp), each printing its figures.
file(GLOB HEXFLOW_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${HEXFLOW_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE HexFlow::mesh HexFlow::metrics HexFlow::flow
    HexFlow::optimize HexFlow::report fmt::fmt OpenMP::OpenMP_CXX)
endforeach()
