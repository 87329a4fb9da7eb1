# Install-time part of cmake/HexFlowInstallHeaders.cmake (run by `cmake --install`).
# In: _hexflow_source_dir, _hexflow_stage_dir (build tree), _hexflow_include_dir (relative to the
# prefix, or absolute), _hexflow_headers (paths relative to the source root).
# Each header is staged with its project includes rewritten, "mesh/x.h" -> <hexflow/mesh/x.h>
# ("hexflow/x.h" -> <hexflow/x.h>), and installed from there with file(INSTALL), which honours
# DESTDIR and records the file in install_manifest.txt.
if(IS_ABSOLUTE "${_hexflow_include_dir}")
  set(_hexflow_dest "${_hexflow_include_dir}")
else()
  set(_hexflow_dest "${CMAKE_INSTALL_PREFIX}/${_hexflow_include_dir}")
endif()
foreach(_h IN LISTS _hexflow_headers)
  file(READ "${_hexflow_source_dir}/${_h}" _text)
  string(REGEX REPLACE "#include \"hexflow/([^\"]+)\"" "#include <hexflow/\\1>" _text "${_text}")
  string(REGEX REPLACE "#include \"([A-Za-z0-9_]+/[^\"]+)\"" "#include <hexflow/\\1>" _text
    "${_text}")
  set(_staged "${_hexflow_stage_dir}/hexflow/${_h}")
  # Written only when the text changed, so that an unchanged header stays "Up-to-date".
  set(_old "")
  if(EXISTS "${_staged}")
    file(READ "${_staged}" _old)
  endif()
  if(NOT _old STREQUAL _text)
    file(WRITE "${_staged}" "${_text}")
  endif()
  get_filename_component(_dir "${_h}" DIRECTORY)
  file(INSTALL DESTINATION "${_hexflow_dest}/hexflow/${_dir}" TYPE FILE FILES "${_staged}")
endforeach()
