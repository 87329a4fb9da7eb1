# Each command lives in its own cmd_<name>.cpp and registers itself (drivers/command.h).
file(GLOB HEXFLOW_DRIVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
find_package(Threads REQUIRED)
add_executable(hexflow ${HEXFLOW_DRIVER_SOURCES})
target_include_directories(hexflow PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hexflow PRIVATE HexFlow::mesh HexFlow::metrics HexFlow::flow
  HexFlow::optimize HexFlow::improve HexFlow::report CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX Threads::Threads)
target_compile_options(hexflow PRIVATE -Wall -Wextra)
install(TARGETS hexflow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
