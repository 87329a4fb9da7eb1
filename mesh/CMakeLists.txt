file(GLOB HEXFLOW_MESH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
# Exodus II (mesh/io/exodus.cpp): the C library of Debian's libexodusii-dev (exodusII.h,
# libexoIIv2c, which brings netCDF with it).
find_path(EXODUSII_INCLUDE_DIR exodusII.h)
find_library(EXODUSII_LIBRARY NAMES exoIIv2c exodus)
if(NOT EXODUSII_INCLUDE_DIR OR NOT EXODUSII_LIBRARY)
  message(FATAL_ERROR "Exodus II not found (exodusII.h, libexoIIv2c): apt-get install libexodusii-dev "
    "libnetcdf-dev (scripts/setup.sh)")
endif()
# The library is not linked but loaded by its soname at the first Exodus file (mesh/io/exodus.cpp):
# it pulls in netCDF, HDF5 and MPI, whose loading would otherwise slow down every command's start.
get_filename_component(EXODUSII_REAL ${EXODUSII_LIBRARY} REALPATH)
execute_process(COMMAND objdump -p ${EXODUSII_REAL} OUTPUT_VARIABLE EXODUSII_DYNAMIC ERROR_QUIET)
string(REGEX MATCH "SONAME +([^ \n]+)" _ "${EXODUSII_DYNAMIC}")
set(EXODUSII_SONAME "${CMAKE_MATCH_1}")
if(NOT EXODUSII_SONAME)
  get_filename_component(EXODUSII_SONAME ${EXODUSII_REAL} NAME)
endif()
hexflow_module(mesh SOURCES ${HEXFLOW_MESH_SOURCES}
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE OpenMeshCore ${CMAKE_DL_LIBS})
target_include_directories(hexflow_mesh SYSTEM PRIVATE ${EXODUSII_INCLUDE_DIR})
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/io/exodus.cpp APPEND PROPERTY
  COMPILE_DEFINITIONS HEXFLOW_EXODUS_SONAME="${EXODUSII_SONAME}")
