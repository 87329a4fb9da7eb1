# One Catch2 executable per module (tests/<module>/CMakeLists.txt), sharing one main.
add_library(hexflow_catch_main OBJECT support/catch_main.cpp)
target_link_libraries(hexflow_catch_main PUBLIC Catch2::Catch2)
set(HEXFLOW_TEST_DATA ${PROJECT_SOURCE_DIR}/data)
foreach(sub mesh metrics flow optimize drivers install)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
