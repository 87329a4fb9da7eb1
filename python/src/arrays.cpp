#include "arrays.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <tuple>

#include "mesh/errors.h"

namespace py = pybind11;

namespace hexflow::py_bindings {

namespace {

std::atomic<std::size_t> g_copies{0};

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string dtype_text(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

py::array as_array(py::handle obj, const char* name) {
  if (py::isinstance<py::array>(obj)) return py::reinterpret_borrow<py::array>(obj);
  try {
    return py::module_::import("numpy").attr("asarray")(obj);
  } catch (py::error_already_set&) {
    throw py::value_error(std::string(name) + ": not an array of numbers");
  }
}

bool native_c_contiguous(const py::array& a, char kind, py::ssize_t itemsize) {
  const py::dtype dt = a.dtype();
  return dt.kind() == kind && dt.itemsize() == itemsize && dt.attr("isnative").cast<bool>() &&
         (a.flags() & py::array::c_style) &&
         reinterpret_cast<std::uintptr_t>(a.data()) % static_cast<std::uintptr_t>(itemsize) == 0;
}

py::array converted(const py::array& a, const char* dtype) {
  ++g_copies;
  return py::module_::import("numpy").attr("ascontiguousarray")(a, py::arg("dtype") = dtype);
}

// The first vertex id out of [0, num_points) in ids[0..total), as validate() words it.
template <class T>
[[noreturn]] void throw_out_of_range(const T* ids, std::size_t total, const CellsArg& c,
                                     const char* name, std::size_t num_points) {
  std::size_t i = 0;
  while (i + 1 < total && ids[i] >= 0 && static_cast<std::uint64_t>(ids[i]) < num_points) ++i;
  throw MeshError(std::string(name) + ": " + c.kind() + " " + std::to_string(i / c.width) +
                  ": vertex index " + std::to_string(ids[i]) + " out of range (" +
                  std::to_string(num_points) + " vertices)");
}

}  // namespace

std::size_t input_copies() { return g_copies.load(); }

PointsArg points_arg(py::handle obj, const char* name) {
  py::array a = as_array(obj, name);
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(std::string(name) + ": expected an array of shape (n, 3), got shape " +
                          shape_text(a));
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::value_error(std::string(name) + ": expected real coordinates (float64), got dtype " +
                          dtype_text(a));
  if (!native_c_contiguous(a, 'f', 8)) a = converted(a, "float64");
  PointsArg p;
  p.data = reinterpret_cast<const Vec3*>(a.data());
  p.size = static_cast<std::size_t>(a.shape(0));
  p.keep = a;
  // Serial SIMD scans, no parallel region: on a loaded machine a region's barrier can cost a
  // scheduling delay, more than these memory-bound scans of the caller's arrays.
  const double* x = static_cast<const double*>(a.data());
  const std::size_t n = 3 * p.size;
  double acc = 0;  // NaN when some coordinate is not finite (inf * 0 is NaN)
#pragma omp simd reduction(+ : acc)
  for (std::size_t i = 0; i < n; ++i) acc += x[i] * 0.0;
  if (acc != 0)
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(x[i]))
        throw MeshError(std::string(name) + ": vertex " + std::to_string(i / 3) +
                        " has a non-finite coordinate");
  return p;
}

CellsArg cells_arg(py::handle obj, const char* name, std::size_t num_points, bool check_ids) {
  py::array a = as_array(obj, name);
  if (a.ndim() != 2 || (a.shape(1) != 8 && a.shape(1) != 4))
    throw py::value_error(std::string(name) +
                          ": expected an array of shape (n, 8) (hexahedra) or (n, 4) (quads), got "
                          "shape " + shape_text(a));
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u')
    throw py::value_error(std::string(name) + ": expected integer vertex ids, got dtype " +
                          dtype_text(a));
  CellsArg c;
  c.width = static_cast<int>(a.shape(1));
  c.size = static_cast<std::size_t>(a.shape(0));
  if (c.size == 0) throw MeshError(std::string(name) + ": no " + (c.width == 8 ? "hexes" : "quads"));
  const std::size_t total = c.size * static_cast<std::size_t>(c.width);
  if (native_c_contiguous(a, 'i', sizeof(int))) {
    c.data = static_cast<const int*>(a.data());
  } else {
    // Other integer types are converted once to int64; native C-contiguous int64 (numpy's
    // default, meshio's cells) is read in place.
    if (!native_c_contiguous(a, 'i', 8)) a = converted(a, "int64");
    c.data64 = static_cast<const std::int64_t*>(a.data());
  }
  c.keep = a;
  if (!check_ids) return c;
  // Serial SIMD scans for the smallest and largest vertex id (as for the points).
  if (c.data) {
    int l = c.data[0], h = c.data[0];
#pragma omp simd reduction(min : l) reduction(max : h)
    for (std::size_t i = 0; i < total; ++i) {
      l = std::min(l, c.data[i]);
      h = std::max(h, c.data[i]);
    }
    if (l < 0 || static_cast<std::int64_t>(h) >= static_cast<std::int64_t>(num_points))
      throw_out_of_range(c.data, total, c, name, num_points);
  } else {
    std::int64_t l = c.data64[0], h = c.data64[0];
#pragma omp simd reduction(min : l) reduction(max : h)
    for (std::size_t i = 0; i < total; ++i) {
      l = std::min(l, c.data64[i]);
      h = std::max(h, c.data64[i]);
    }
    if (l < 0 || h >= static_cast<std::int64_t>(num_points))
      throw_out_of_range(c.data64, total, c, name, num_points);
  }
  return c;
}

void throw_bad_cell_id(const CellsArg& c, const char* name, std::size_t num_points) {
  const std::size_t total = c.size * static_cast<std::size_t>(c.width);
  if (c.data) throw_out_of_range(c.data, total, c, name, num_points);
  throw_out_of_range(c.data64, total, c, name, num_points);
}

namespace {
template <class Cell>
std::vector<Cell> cells_vector(const CellsArg& c) {
  if (c.data) {
    const Cell* p = reinterpret_cast<const Cell*>(c.data);
    return std::vector<Cell>(p, p + c.size);
  }
  // int64 ids, all in [0, num_points) (checked by cells_arg), so each fits an int.
  std::vector<Cell> out(c.size);
  const std::size_t w = std::tuple_size<Cell>::value;
  for (std::size_t i = 0; i < c.size; ++i)
    for (std::size_t k = 0; k < w; ++k) out[i][k] = static_cast<int>(c.data64[w * i + k]);
  return out;
}
}  // namespace

std::vector<Hex> CellsArg::hexes() const { return cells_vector<Hex>(*this); }

std::vector<Quad> CellsArg::quads() const { return cells_vector<Quad>(*this); }

py::array_t<double> points_array(std::vector<Vec3>&& points) {
  const auto n = static_cast<py::ssize_t>(points.size());
  return owning_array(std::move(points), py::dtype::of<double>(), {n, 3});
}

py::array_t<int> cells_array(std::vector<Hex>&& cells) {
  const auto n = static_cast<py::ssize_t>(cells.size());
  return owning_array(std::move(cells), py::dtype::of<int>(), {n, 8});
}

py::array_t<int> cells_array(std::vector<Quad>&& cells) {
  const auto n = static_cast<py::ssize_t>(cells.size());
  return owning_array(std::move(cells), py::dtype::of<int>(), {n, 4});
}

py::array_t<double> values_array(std::vector<double>&& values) {
  const auto n = static_cast<py::ssize_t>(values.size());
  return owning_array(std::move(values), py::dtype::of<double>(), {n});
}

}  // namespace hexflow::py_bindings
