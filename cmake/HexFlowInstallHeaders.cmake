# Installs the public headers of a module below include/hexflow/<module>/.
#
# Inside the project a header includes another as "mesh/hex_mesh.h" (the source root is the
# include root). Installed headers must not put bare mesh/, flow/, ... folders on a consumer's
# include path, so at install time each public header is copied with its project includes
# rewritten: #include "mesh/x.h" becomes #include <hexflow/mesh/x.h>. The installed include root
# is include/ only; consumers write #include <hexflow/improve/pipeline.h>.
#
# Internal headers are not installed: every *_detail.h, and the list below (headers that include
# Ceres, OpenMesh or CLI11, or that only the module's own sources use). A test
# (tests/install/check_installed_headers.cmake) fails when an installed header includes a Ceres,
# OpenMesh or CLI11 header, or a project header that is not installed.
set(HEXFLOW_INTERNAL_HEADERS
  mesh/io/openmesh_detail.h       # OpenMesh types
  optimize/condition_cost.h       # Ceres cost functions
  optimize/untangle_cost.h        # Ceres cost functions
  optimize/frame_energy.h         # kernels of the Ceres costs
  optimize/optimize_patches.h     # the optimiser's internals
  optimize/patches.h
  optimize/surface_constraint.h
  CACHE INTERNAL "Headers (relative to the source root) that are not installed")

set(HEXFLOW_HEADER_REWRITE_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/HexFlowRewriteHeaders.cmake)

# The public headers of module `name` (relative to the source root), sorted, into `out`.
function(hexflow_public_headers name out)
  file(GLOB_RECURSE all CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}
    ${PROJECT_SOURCE_DIR}/${name}/*.h)
  set(public)
  foreach(h IN LISTS all)
    if(h MATCHES "_detail\\.h$")
      continue()
    endif()
    list(FIND HEXFLOW_INTERNAL_HEADERS "${h}" internal)
    if(internal GREATER -1)
      continue()
    endif()
    list(APPEND public "${h}")
  endforeach()
  list(SORT public)
  set(${out} ${public} PARENT_SCOPE)
endfunction()

# install() rule for the public headers of module `name`.
function(hexflow_install_headers name)
  hexflow_public_headers(${name} headers)
  if(NOT headers)
    return()
  endif()
  set_property(GLOBAL APPEND PROPERTY HEXFLOW_PUBLIC_HEADERS ${headers})
  install(CODE "
    set(_hexflow_source_dir \"${PROJECT_SOURCE_DIR}\")
    set(_hexflow_stage_dir \"${PROJECT_BINARY_DIR}/install-headers\")
    set(_hexflow_include_dir \"${CMAKE_INSTALL_INCLUDEDIR}\")
    set(_hexflow_headers \"${headers}\")
    include(\"${HEXFLOW_HEADER_REWRITE_SCRIPT}\")")
endfunction()
