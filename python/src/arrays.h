// numpy arrays in and out of the library's types.
//
// In: points as an (n, 3) array of real numbers; a C-contiguous, aligned float64 array is read
// in place (no copy), anything else (float32, integers, Fortran order, strided views, lists) is
// converted once into a float64 copy. Cells as an (m, 8) (hexahedra) or (m, 4) (quads) array of
// integers; C-contiguous int32 and int64 are read in place, other integer types are converted
// (to int64). A wrong shape or dtype throws pybind11::value_error naming the argument; vertex
// ids out of range and non-finite coordinates throw MeshError with validate()'s messages.
// Out: std::vectors are moved into numpy arrays that own them (no copy).
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "mesh/types.h"

namespace hexflow::py_bindings {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
static_assert(sizeof(Hex) == 8 * sizeof(int) && sizeof(Quad) == 4 * sizeof(int),
              "Hex and Quad must be packed ints");

// Number of input arrays converted (copied) so far; the tests read it to check that the
// zero-copy path is taken (hexflow._core._input_copies()).
std::size_t input_copies();

struct PointsArg {
  const Vec3* data = nullptr;
  std::size_t size = 0;
  pybind11::object keep;  // the array read (the caller's, or the converted copy)
  std::vector<Vec3> vector() const { return std::vector<Vec3>(data, data + size); }
};

struct CellsArg {
  int width = 0;          // 8: hexahedra, 4: quads
  // The vertex ids, read in place: int32 ids in `data`, or (numpy int64, as meshio gives them)
  // int64 ids in `data64`; the other is null. Other integer dtypes are converted to int64 once.
  const int* data = nullptr;
  const std::int64_t* data64 = nullptr;
  std::size_t size = 0;   // number of cells
  pybind11::object keep;
  const char* kind() const { return width == 8 ? "hex" : "quad"; }
  std::vector<Hex> hexes() const;  // a copy as int ids (the ids are checked to fit)
  std::vector<Quad> quads() const;
};

// Call with the GIL held. Checks the shape and dtype (and, for points, finiteness; for cells,
// that there is at least one and that every vertex id is in [0, num_points)).
PointsArg points_arg(pybind11::handle obj, const char* name);
// check_ids = false: the vertex ids are not scanned (the caller checks them as it goes, e.g.
// hex_mesh_quality_checked, and calls throw_bad_cell_id when one is out of range).
CellsArg cells_arg(pybind11::handle obj, const char* name, std::size_t num_points,
                   bool check_ids = true);
// Throws MeshError naming the first cell with a vertex id out of [0, num_points) and the id.
[[noreturn]] void throw_bad_cell_id(const CellsArg& cells, const char* name,
                                    std::size_t num_points);

// Arrays that own the vector's memory (GIL held).
pybind11::array_t<double> points_array(std::vector<Vec3>&& points);
pybind11::array_t<int> cells_array(std::vector<Hex>&& cells);
pybind11::array_t<int> cells_array(std::vector<Quad>&& cells);
pybind11::array_t<double> values_array(std::vector<double>&& values);

// Wraps an owned std::vector<T> as a numpy array of the given shape and dtype.
template <class T>
pybind11::array owning_array(std::vector<T>&& v, pybind11::dtype dtype,
                             std::vector<pybind11::ssize_t> shape) {
  auto* heap = new std::vector<T>(std::move(v));
  pybind11::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  std::vector<pybind11::ssize_t> strides(shape.size());
  pybind11::ssize_t s = dtype.itemsize();
  for (std::size_t i = shape.size(); i-- > 0;) {
    strides[i] = s;
    s *= shape[i];
  }
  return pybind11::array(dtype, shape, strides, heap->data(), owner);
}

}  // namespace hexflow::py_bindings
