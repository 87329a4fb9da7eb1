#include "options.h"

#include <climits>
#include <cmath>
#include <limits>
#include <functional>
#include <type_traits>

#include "mesh/errors.h"

namespace py = pybind11;

namespace hexflow::py_bindings {

namespace {

using Options = PipelineOptions;

// A keyword: its Python type, how it is read from and written to the options, and its help.
struct Option {
  const char* name;
  const char* type;  // "bool", "int", "float"
  const char* help;
  std::function<py::object(const Options&)> get;
  std::function<void(Options&, py::handle)> set;
};

bool as_bool(py::handle v, const char* name) {
  if (!py::isinstance<py::bool_>(v) &&
      !(py::hasattr(v, "dtype") && py::str(v.attr("dtype")).cast<std::string>() == "bool"))
    throw OptionsError(std::string(name) + ": expected True or False, got " +
                       py::repr(v).cast<std::string>());
  return v.cast<bool>();
}

int as_int(py::handle v, const char* name) {
  if (py::isinstance<py::bool_>(v) || !py::hasattr(v, "__index__"))
    throw OptionsError(std::string(name) + ": expected an integer, got " +
                       py::repr(v).cast<std::string>());
  const long long x = py::int_(v.attr("__index__")()).cast<long long>();
  if (x < INT_MIN || x > INT_MAX) throw OptionsError(std::string(name) + ": " + std::to_string(x) + " is out of range");
  return static_cast<int>(x);
}

double as_float(py::handle v, const char* name) {
  if (py::isinstance<py::bool_>(v) || !py::hasattr(v, "__float__") || py::isinstance<py::str>(v))
    throw OptionsError(std::string(name) + ": expected a number, got " +
                       py::repr(v).cast<std::string>());
  return py::reinterpret_borrow<py::object>(v).attr("__float__")().cast<double>();
}

// A keyword that is one field of the options; `field` returns a reference to it.
template <class F>
Option field(const char* name, const char* help, F field) {
  using T = std::remove_reference_t<decltype(field(std::declval<Options&>()))>;
  Option o{name, std::is_same_v<T, bool> ? "bool" : std::is_same_v<T, int> ? "int" : "float", help,
           [field](const Options& opts) { return py::cast(field(const_cast<Options&>(opts))); },
           [field, name](Options& opts, py::handle v) {
             if constexpr (std::is_same_v<T, bool>) field(opts) = as_bool(v, name);
             else if constexpr (std::is_same_v<T, int>) field(opts) = as_int(v, name);
             else field(opts) = as_float(v, name);
           }};
  return o;
}

// A number that may be absent (None; infinity inside): a budget or a target.
template <class F>
Option optional_number(const char* name, const char* help, F field) {
  return {name, "float", help,
          [field](const Options& opts) {
            const double v = field(const_cast<Options&>(opts));
            return std::isfinite(v) ? py::object(py::float_(v)) : py::object(py::none());
          },
          [field, name](Options& opts, py::handle v) {
            field(opts) = v.is_none() ? std::numeric_limits<double>::infinity() : as_float(v, name);
          }};
}

// A no_... flag: True sets the field false.
template <class F>
Option negated(const char* name, const char* help, F field) {
  return {name, "bool", help,
          [field](const Options& opts) { return py::cast(!field(const_cast<Options&>(opts))); },
          [field, name](Options& opts, py::handle v) { field(opts) = !as_bool(v, name); }};
}

const std::vector<Option>& options_table() {
  static const std::vector<Option> table = {
      field("denoise", "smooth the surface first (surface diffusion along the normals); otherwise "
                       "the input surface is kept",
            [](Options& o) -> bool& { return o.flow.surface.denoise; }),
      field("normal_steps", "surface diffusion steps (denoise)",
            [](Options& o) -> int& { return o.flow.surface.normal_steps; }),
      negated("all_normal_steps",
              "run every normal step (by default a step after the first that moves the shape "
              "coherently, rather than noise, is undone and ends the steps)",
              [](Options& o) -> bool& { return o.flow.surface.stop_at_shape; }),
      field("tangent_steps", "tangent mass-centre steps on the surface",
            [](Options& o) -> int& { return o.flow.surface.tangent_steps; }),
      field("interior_steps", "interior mass-centre relaxation steps (hex meshes)",
            [](Options& o) -> int& { return o.flow.interior_steps; }),
      field("dt", "surface diffusion time step; 0 = automatic (h^4/2)",
            [](Options& o) -> double& { return o.flow.surface.dt; }),
      {"feature_angle", "float",
       "dihedral angle (degrees) above which an edge is a sharp feature (sets the flow's and the "
       "optimisation's alike; default 30)",
       [](const Options& o) {  // None: each module's own default
         return o.flow.surface.feature_angle_deg == o.optimize.feature_angle_deg
                    ? py::object(py::cast(o.optimize.feature_angle_deg))
                    : py::object(py::none());
       },
       [](Options& o, py::handle v) {
         const double a = as_float(v, "feature_angle");
         if (!(a >= 0)) throw OptionsError("feature_angle: must be >= 0 degrees");
         o.surface_domain.feature_angle_deg = a;
         o.flow.surface.feature_angle_deg = a;
         o.optimize.feature_angle_deg = a;
       }},
      negated("no_tangent", "no tangent movement of surface vertices",
              [](Options& o) -> bool& { return o.flow.surface.tangent; }),
      field("fixed_boundary", "boundary vertices do not move (by default they slide on the surface)",
            [](Options& o) -> bool& { return o.optimize.fixed_boundary; }),
      {"free_boundary", "bool",
       "accepted for compatibility and changes nothing: boundary vertices slide on the surface by "
       "default (fixed_boundary holds them)",
       [](const Options&) { return py::object(py::bool_(false)); },
       [](Options&, py::handle v) { (void)as_bool(v, "free_boundary"); }},
      field("surface_tolerance", "distance (mesh units) a boundary vertex may keep from the surface",
            [](Options& o) -> double& { return o.optimize.surface_tolerance; }),
      optional_number("max_seconds", "time budget of the optimisation (seconds; None: no budget)",
                      [](Options& o) -> double& { return o.optimize.max_seconds; }),
      optional_number("target_scaled_jacobian",
                      "stop raising the worst scaled Jacobian once it reaches this (None: until no "
                      "move raises it)",
                      [](Options& o) -> double& { return o.optimize.target_scaled_jacobian; }),
      field("min_scaled_jacobian", "elements with a smaller scaled Jacobian are bad (optimised)",
            [](Options& o) -> double& { return o.optimize.min_scaled_jacobian; }),
      field("max_condition", "elements with a larger condition number are bad (optimised)",
            [](Options& o) -> double& { return o.optimize.max_condition; }),
      field("final_pass_steps", "combined: steps of the final smart flow pass (0 = none)",
            [](Options& o) -> int& { return o.final_pass_steps; }),
      negated("no_fallback", "combined: do not also optimise the input alone as a second candidate",
              [](Options& o) -> bool& { return o.fallback; }),
      negated("no_keep_grading",
              "hex flow: plain mass-centre relaxation as in the paper (evens out cell sizes); by "
              "default the input's grading is kept",
              [](Options& o) -> bool& { return o.flow.keep_grading; }),
  };
  return table;
}

std::string names() {
  std::string s;
  for (const Option& o : options_table()) s += (s.empty() ? "" : ", ") + std::string(o.name);
  return s;
}

}  // namespace

std::vector<OptionInfo> option_infos() {
  const Options defaults;
  std::vector<OptionInfo> out;
  for (const Option& o : options_table()) out.push_back({o.name, o.type, o.help, o.get(defaults)});
  return out;
}

PipelineOptions pipeline_options(const py::dict& kwargs) {
  Options o;
  for (const auto& kv : kwargs) {
    const std::string key = py::str(kv.first).cast<std::string>();
    const Option* opt = nullptr;
    for (const Option& x : options_table())
      if (key == x.name) opt = &x;
    if (!opt) throw OptionsError("unknown option '" + key + "' (options: " + names() + ")");
    opt->set(o, kv.second);
  }
  o.validate();
  return o;
}

py::dict options_dict(const PipelineOptions& options) {
  py::dict d;
  d["mode"] = to_string(options.mode);
  for (const Option& o : options_table()) d[o.name] = o.get(options);
  return d;
}

}  // namespace hexflow::py_bindings
