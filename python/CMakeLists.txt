# The Python module hexflow: the C++ extension hexflow._core (pybind11) and the package's Python
# files, laid out as an importable package in the build tree: build/python/hexflow/. Putting
# build/python on sys.path (scripts/setup.sh does it with a .pth file) makes `import hexflow`
# work; `cmake --install` copies the package into Python3_SITEARCH below the prefix.
pybind11_add_module(hexflow_python NO_EXTRAS
  src/module.cpp src/arrays.cpp src/options.cpp src/json_py.cpp)
target_include_directories(hexflow_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hexflow_python PRIVATE HexFlow::improve HexFlow::report HexFlow::mesh HexFlow::metrics
  nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
target_compile_options(hexflow_python PRIVATE -Wall -Wextra)
set(HEXFLOW_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "build/python: holds the package hexflow")
set_target_properties(hexflow_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${HEXFLOW_PYTHON_DIR}/hexflow)

file(GLOB HEXFLOW_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hexflow/*.py)
foreach(f ${HEXFLOW_PYTHON_FILES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${HEXFLOW_PYTHON_DIR}/hexflow/${name} COPYONLY)
endforeach()

# Relative to the prefix: on Debian lib/python3.X/dist-packages (on sys.path of /usr/bin/python3
# for the prefix /usr/local), elsewhere the interpreter's posix_prefix site-packages.
if(NOT HEXFLOW_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c [=[
import sys, sysconfig
if "posix_local" in sysconfig.get_scheme_names():
    print("lib/python%d.%d/dist-packages" % sys.version_info[:2])
else:
    print(sysconfig.get_path("platlib", "posix_prefix", vars={"base": "", "platbase": ""}).lstrip("/"))
]=] OUTPUT_VARIABLE dir OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(HEXFLOW_PYTHON_INSTALL_DIR ${dir} CACHE PATH "Where cmake --install puts the package hexflow (relative to the prefix)")
endif()
install(TARGETS hexflow_python LIBRARY DESTINATION ${HEXFLOW_PYTHON_INSTALL_DIR}/hexflow)
install(FILES ${HEXFLOW_PYTHON_FILES} DESTINATION ${HEXFLOW_PYTHON_INSTALL_DIR}/hexflow)
