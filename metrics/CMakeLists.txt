file(GLOB HEXFLOW_METRICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hexflow_module(metrics SOURCES ${HEXFLOW_METRICS_SOURCES}
  PUBLIC HexFlow::mesh OpenMP::OpenMP_CXX)
# Verdict-exact values: no fused multiply-add contraction, so that the vectorised clones
# (AVX2 / AVX-512, chosen at run time) compute bit for bit what the scalar path computes.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(hexflow_metrics PRIVATE -ffp-contract=off)
endif()
