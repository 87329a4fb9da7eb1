# libFuzzer harnesses of the readers, one executable per format (fuzz_<format>), each with a
# seed corpus in corpus/<format>/. Built only with clang and -DHEXFLOW_FUZZ=ON (see
# scripts/fuzz.sh); the mesh library is then instrumented for coverage and sanitizers.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HEXFLOW_FUZZ needs clang (CXX=clang++); the compiler is ${CMAKE_CXX_COMPILER_ID}")
endif()
set(HEXFLOW_FUZZ_SANITIZERS address,undefined)
target_compile_options(hexflow_mesh PRIVATE -fsanitize=fuzzer-no-link,${HEXFLOW_FUZZ_SANITIZERS}
  -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
target_link_options(hexflow_mesh INTERFACE -fsanitize=${HEXFLOW_FUZZ_SANITIZERS})
# name:format:extension (exodus: the library opens a path, so the harness writes a file)
foreach(spec vtk:vtk-legacy:vtk vtu:vtu:vtu gmsh:gmsh:msh medit:medit:mesh mfem:mfem:mesh off:off:off ply:ply:ply obj:obj:obj inp:abaqus:inp
    exodus:exodus:exo)
  string(REPLACE ":" ";" parts ${spec})
  list(GET parts 0 name)
  list(GET parts 1 format)
  list(GET parts 2 ext)
  add_executable(fuzz_${name} fuzz_reader.cpp)
  target_compile_definitions(fuzz_${name} PRIVATE HEXFLOW_FUZZ_FORMAT="${format}"
    HEXFLOW_FUZZ_FILE="fuzz.${ext}")
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,${HEXFLOW_FUZZ_SANITIZERS}
    -fno-sanitize-recover=undefined -g)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,${HEXFLOW_FUZZ_SANITIZERS})
  target_link_libraries(fuzz_${name} PRIVATE HexFlow::mesh)
  if(name STREQUAL "exodus")
    # netCDF-4 (HDF5) inputs are skipped: see fuzz_reader.cpp.
    target_compile_definitions(fuzz_${name} PRIVATE HEXFLOW_FUZZ_NEEDS_FILE=1 HEXFLOW_FUZZ_SKIP_HDF5=1)
  endif()
  list(APPEND HEXFLOW_FUZZ_TARGETS fuzz_${name})
endforeach()
add_custom_target(fuzzers DEPENDS ${HEXFLOW_FUZZ_TARGETS})
