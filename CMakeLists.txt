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
option(HEXFLOW_WERROR "Treat compiler warnings as errors (every target: libraries, CLI, tests, benchmarks)" OFF)
if(HEXFLOW_WERROR)
  add_compile_options(-Werror)
endif()
option(HEXFLOW_FUZZ "Build the libFuzzer harnesses of the readers (tests/fuzz/, clang only)" OFF)

include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(Ceres REQUIRED)
find_package(OpenMP REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)

# The one version: hexflow/version.h (HEXFLOW_VERSION "x.y.z") is generated from project().
configure_file(cmake/version.h.in ${PROJECT_BINARY_DIR}/include/hexflow/version.h @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/include/hexflow/version.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hexflow)

# Installed headers: the public headers of each module, below include/hexflow/<module>/, so a
# consumer includes <hexflow/mesh/hex_mesh.h> (cmake/HexFlowInstallHeaders.cmake).
include(cmake/HexFlowInstallHeaders.cmake)

# Every module is one library target HexFlow::<module>; inside the project headers are included
# as "<module>/<file>.h" from the source root; installed, as <hexflow/<module>/<file>.h>.
function(hexflow_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(hexflow_${name} ${M_SOURCES})
  add_library(HexFlow::${name} ALIAS hexflow_${name})
  set_target_properties(hexflow_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME hexflow_${name})
  target_include_directories(hexflow_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(hexflow_${name} PUBLIC ${M_PUBLIC} PRIVATE ${M_PRIVATE})
  target_compile_options(hexflow_${name} PRIVATE -Wall -Wextra)
  install(TARGETS hexflow_${name} EXPORT HexFlowTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  hexflow_install_headers(${name})
  set_property(GLOBAL APPEND PROPERTY HEXFLOW_MODULES hexflow_${name})
endfunction()

add_subdirectory(mesh)
add_subdirectory(metrics)
add_subdirectory(flow)
add_subdirectory(optimize)
add_subdirectory(improve)

# HexFlow::HexFlow: every module (mesh, metrics, flow, optimize, improve, ...) and the version
# header, for consumers that want the whole library.
get_property(HEXFLOW_MODULE_TARGETS GLOBAL PROPERTY HEXFLOW_MODULES)
add_library(hexflow_hexflow INTERFACE)
add_library(HexFlow::HexFlow ALIAS hexflow_hexflow)
set_target_properties(hexflow_hexflow PROPERTIES EXPORT_NAME HexFlow)
target_link_libraries(hexflow_hexflow INTERFACE ${HEXFLOW_MODULE_TARGETS})
target_include_directories(hexflow_hexflow INTERFACE
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
install(TARGETS hexflow_hexflow EXPORT HexFlowTargets)

# The JSON serialisers of the typed results (not installed; drivers, python and tests link it).
add_subdirectory(report)

add_subdirectory(drivers)
# The CLI prints HEXFLOW_VERSION (hexflow/version.h).
target_link_libraries(hexflow PRIVATE HexFlow::HexFlow)

# The Python module hexflow (python/), built for the system's python3: on Debian, numpy, meshio
# and VTK are packages of /usr/bin/python3, so that interpreter is taken over another python3
# earlier on PATH (pass -DPython3_EXECUTABLE=... to choose one).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(Python3_FOUND AND pybind11_FOUND)
  set(HEXFLOW_PYTHON_DEFAULT ON)
else()
  set(HEXFLOW_PYTHON_DEFAULT OFF)
endif()
option(HEXFLOW_BUILD_PYTHON "Build the Python module hexflow (needs pybind11 and Python 3 headers)"
  ${HEXFLOW_PYTHON_DEFAULT})
if(HEXFLOW_BUILD_PYTHON)
  add_subdirectory(python)
endif()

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

# CMake package: find_package(HexFlow) gives HexFlow::HexFlow and HexFlow::mesh, HexFlow::metrics, ...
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
