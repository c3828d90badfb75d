#include "arrays.hpp"

#include <cmath>
#include <cstring>

namespace spa_python {

std::string shape_string(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

DoubleArray floating_array(const py::handle& value, const std::string& what,
                           const std::vector<py::ssize_t>& shape, bool leading_dims) {
  py::array a = py::array::ensure(value);
  if (!a) throw py::value_error(what + ": expected a NumPy array or a sequence of numbers");
  const char kind = a.dtype().kind();
  if (kind != 'f')
    throw py::value_error(what + " has dtype " + std::string(py::str(a.dtype())) +
                          ": expected a floating dtype (float32 or float64)");
  const auto need = static_cast<py::ssize_t>(shape.size());
  bool ok = leading_dims ? a.ndim() >= need : a.ndim() == need;
  for (py::ssize_t k = 0; ok && k < need; ++k) {
    const py::ssize_t want = shape[static_cast<std::size_t>(k)];
    if (want >= 0 && a.shape(a.ndim() - need + k) != want) ok = false;
  }
  if (!ok) {
    std::string expected = "(";
    if (leading_dims) expected += "..., ";
    for (py::ssize_t k = 0; k < need; ++k) {
      const auto w = shape[static_cast<std::size_t>(k)];
      expected += (k ? ", " : "") + (w >= 0 ? std::to_string(w) : std::string("any"));
    }
    expected += need == 1 && !leading_dims ? ",)" : ")";
    throw py::value_error(what + " has shape " + shape_string(a) + ": expected " + expected);
  }
  return DoubleArray::ensure(a);
}

void check_finite(const double* x, py::ssize_t count, const std::string& what) {
  for (py::ssize_t k = 0; k < count; ++k)
    if (!std::isfinite(x[k]))
      throw py::value_error(what + "[" + std::to_string(k) + "] = " + std::to_string(x[k]) +
                            ": expected a finite number");
}

py::array_t<std::uint8_t> frame_array(const spa::RgbImage& image) {
  py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(image.height),
                                 static_cast<py::ssize_t>(image.width), py::ssize_t{3}});
  std::memcpy(out.mutable_data(), image.pixels.data(), image.pixels.size());
  return out;
}

DoubleArray vector_array(const double* x, py::ssize_t size) {
  DoubleArray out(size);
  std::copy(x, x + size, out.mutable_data());
  return out;
}

void read_rows(const py::dict& d, const char* key, Eigen::ArrayX2d& out) {
  const DoubleArray a = floating_array(d[key], std::string("state[") + key + "]", {-1, 2});
  out.resize(a.shape(0), 2);
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (int k = 0; k < 2; ++k) out(i, k) = a.at(i, k);
}

}  // namespace spa_python
