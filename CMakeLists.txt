cmake_minimum_required(VERSION 3.20)
project(HexFlow VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HEXFLOW_BUILD_TESTS "Build the Catch2 tests" ON)
option(HEXFLOW_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(HEXFLOW_FUZZ "Build the libFuzzer harnesses of the readers (tests/fuzz/, clang only)" OFF)

include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(Ceres REQUIRED)
find_package(OpenMP REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)

# Every module is one library target HexFlow::<module>; headers are included as
# "<module>/<file>.h" from the source root (installed below include/hexflow).
function(hexflow_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(hexflow_${name} ${M_SOURCES})
  add_library(HexFlow::${name} ALIAS hexflow_${name})
  set_target_properties(hexflow_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME hexflow_${name})
  target_include_directories(hexflow_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hexflow>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(hexflow_${name} PUBLIC ${M_PUBLIC} PRIVATE ${M_PRIVATE})
  target_compile_options(hexflow_${name} PRIVATE -Wall -Wextra)
  install(TARGETS hexflow_${name} EXPORT HexFlowTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${name}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hexflow/${name}
    FILES_MATCHING PATTERN "*.h"
    PATTERN "*_detail.h" EXCLUDE)
endfunction()

add_subdirectory(mesh)
add_subdirectory(metrics)
add_subdirectory(flow)
add_subdirectory(optimize)
add_subdirectory(improve)
add_subdirectory(drivers)

if(HEXFLOW_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(HEXFLOW_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(HEXFLOW_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  enable_testing()
  include(CTest)
  include(Catch)
  add_subdirectory(tests)
endif()

# CMake package: find_package(HexFlow) gives HexFlow::mesh, HexFlow::metrics, ...
include(CMakePackageConfigHelpers)
install(EXPORT HexFlowTargets NAMESPACE HexFlow:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/HexFlow)
configure_package_config_file(cmake/HexFlowConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/HexFlowConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/HexFlow)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/HexFlowConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/HexFlowConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/HexFlowConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/HexFlow)
