#pragma once
// NumPy in and out for spa_marl._core: floating arrays of a given shape checked with messages that
// name the argument, and Eigen rows, vectors and frames copied into new arrays.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>
#include <vector>

#include "spa/flocking/episode_raster.hpp"

namespace spa_python {

namespace py = pybind11;
using DoubleArray = py::array_t<double, py::array::c_style>;

/// "(3, 15)", as NumPy prints a shape.
std::string shape_string(const py::array& a);

/// A floating array of the given trailing shape (-1: any) as C-contiguous doubles. Refuses
/// integer, boolean and object dtypes: an integer action is almost always a mistake.
DoubleArray floating_array(const py::handle& value, const std::string& what,
                           const std::vector<py::ssize_t>& shape, bool leading_dims = false);

/// ValueError naming what[k] unless every x[k] is finite.
void check_finite(const double* x, py::ssize_t count, const std::string& what);

/// An RGB frame as an array [H, W, 3] uint8.
py::array_t<std::uint8_t> frame_array(const spa::RgbImage& image);

DoubleArray vector_array(const double* x, py::ssize_t size);

/// An Eigen array of rows as a float64 array [rows, cols].
template <class Rows>
DoubleArray rows_array(const Rows& a) {
  DoubleArray out({static_cast<py::ssize_t>(a.rows()), static_cast<py::ssize_t>(a.cols())});
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index k = 0; k < a.cols(); ++k) out.mutable_at(i, k) = a(i, k);
  return out;
}

/// d[key] (a float64 array [rows, 2] of any rows) into `out`; ValueError naming state[key].
void read_rows(const py::dict& d, const char* key, Eigen::ArrayX2d& out);
/// d[key] (a float64 vector of `size` entries, -1: any) into `out`.
template <class Vector>
void read_vector(const py::dict& d, const char* key, Vector& out, py::ssize_t size) {
  const DoubleArray a = floating_array(d[key], std::string("state[") + key + "]", {size});
  out.resize(a.shape(0));
  std::copy(a.data(), a.data() + a.shape(0), out.data());
}

}  // namespace spa_python
