// Keyword arguments of hexflow.improve() and hexflow.compare(): the command line's pipeline
// flags (drivers/pipeline_flags.cpp) with '-' written '_' (free_boundary=True for
// --free-boundary). One row of kOptions (options.cpp) per keyword.
#pragma once
#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "improve/pipeline.h"

namespace hexflow::py_bindings {

struct OptionInfo {
  std::string name, type, help;
  pybind11::object default_value;
};

// The keywords with their types, help and default values (GIL held).
std::vector<OptionInfo> option_infos();

// Options from keyword arguments (GIL held). An unknown keyword, a value of the wrong type or an
// invalid value throws OptionsError naming the keyword.
PipelineOptions pipeline_options(const pybind11::dict& kwargs);

// The options' values as {keyword: value} (for reports), mode included.
pybind11::dict options_dict(const PipelineOptions& options);

}  // namespace hexflow::py_bindings
