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
hexflow_module(mesh SOURCES ${HEXFLOW_MESH_SOURCES}
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE OpenMeshCore ${EXODUSII_LIBRARY})
target_include_directories(hexflow_mesh SYSTEM PRIVATE ${EXODUSII_INCLUDE_DIR})
