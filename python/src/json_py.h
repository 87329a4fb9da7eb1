// nlohmann::json -> Python objects (dict, list, str, int, float, bool, None), for the reports'
// to_dict() and the stages' details. Call with the GIL held.
#pragma once
#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>

namespace hexflow::py_bindings {

pybind11::object to_python(const nlohmann::json& j);

}  // namespace hexflow::py_bindings
