# A downstream project that links the installed HexFlow through its CMake package.
cmake_minimum_required(VERSION 3.20)
project(hexflow_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(HexFlow REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE HexFlow::mesh HexFlow::metrics)
