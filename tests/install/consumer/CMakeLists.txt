# A downstream project that links the installed HexFlow through its CMake package:
#   consumer        reads, improves with the pipeline (improve/pipeline.h), writes;
#   headers_alone   one translation unit per installed header, each including only that header,
#                   so every installed header compiles on its own with the installed include
#                   path alone (a header that includes a non-installed one fails here).
cmake_minimum_required(VERSION 3.20)
project(hexflow_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(HexFlow REQUIRED)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE HexFlow::HexFlow)

get_target_property(_includes HexFlow::mesh INTERFACE_INCLUDE_DIRECTORIES)
list(GET _includes 0 _root)
file(GLOB_RECURSE _headers RELATIVE ${_root} ${_root}/hexflow/*.h)
list(SORT _headers)
set(_sources)
foreach(h IN LISTS _headers)
  string(MAKE_C_IDENTIFIER ${h} id)
  set(src ${CMAKE_CURRENT_BINARY_DIR}/alone/${id}.cpp)
  file(WRITE ${src}.new "#include <${h}>\n")
  configure_file(${src}.new ${src} COPYONLY)
  list(APPEND _sources ${src})
endforeach()
add_library(headers_alone OBJECT ${_sources})
target_link_libraries(headers_alone PRIVATE HexFlow::HexFlow)
