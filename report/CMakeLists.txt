# HexFlow::report: the JSON serialisers of the library's typed results (report_json.h), used by
# the CLI (drivers/), the Python module and the tests. Not installed, and not part of
# HexFlow::HexFlow: no library target depends on nlohmann_json.
add_library(hexflow_report STATIC report_json.cpp)
add_library(HexFlow::report ALIAS hexflow_report)
target_include_directories(hexflow_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hexflow_report PUBLIC HexFlow::improve nlohmann_json::nlohmann_json)
target_compile_options(hexflow_report PRIVATE -Wall -Wextra)
