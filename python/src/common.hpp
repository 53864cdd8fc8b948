#pragma once
// What every binding file shares: numpy conversions that use an input in place when it already has the
// right dtype and C layout (and convert it once otherwise), feature-index arrays as sparse_features, and
// the registration functions of each part of the module.

#include <Eigen/Core>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <type_traits>

#include "nexting/core/check.hpp"
#include "nexting/features/sparse_features.hpp"

namespace nexting::python {

namespace py = pybind11;

void bind_features(py::module_& m);
void bind_learn(py::module_& m);
void bind_horde(py::module_& m);
void bind_critterbot(py::module_& m);
void bind_eval(py::module_& m);

/// Raises TypeError unless the array holds numbers (bool, integer or floating point).
inline void require_numeric(const py::array& a, const char* what) {
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    throw py::type_error(std::string(what) + " must be a numeric array, got dtype " +
                         py::str(a.dtype()).cast<std::string>());
}

/// obj as a C-contiguous array of T: the same memory when it already is one, else one converted copy.
template <class T>
py::array_t<T, py::array::c_style> as_array(const py::handle& obj, const char* what) {
  py::array any = py::array::ensure(obj);
  if (!any) throw py::type_error(std::string(what) + " must be array-like");
  require_numeric(any, what);
  auto out = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(any);
  if (!out) throw py::type_error(std::string(what) + " could not be converted to " + py::type_id<T>());
  return out;
}

/// Requires a to have shape.size() dimensions of these sizes; a size of -1 accepts any size.
template <class Array>
const Array& require_shape(const Array& a, const char* what, std::initializer_list<long> shape) {
  if (static_cast<std::size_t>(a.ndim()) != shape.size())
    throw py::value_error(std::string(what) + " must have " + std::to_string(shape.size()) + " dimension(s), got " +
                          std::to_string(a.ndim()));
  std::size_t d = 0;
  for (long expected : shape) {
    if (expected >= 0 && a.shape(static_cast<py::ssize_t>(d)) != expected)
      throw py::value_error(std::string(what) + " has size " + std::to_string(a.shape(static_cast<py::ssize_t>(d))) +
                            " in dimension " + std::to_string(d) + ", expected " + std::to_string(expected));
    ++d;
  }
  return a;
}

/// As as_array, with require_shape.
template <class T>
py::array_t<T, py::array::c_style> as_array(const py::handle& obj, const char* what, std::initializer_list<long> shape) {
  auto a = as_array<T>(obj, what);
  require_shape(a, what, shape);
  return a;
}

/// Every value of a float array finite, else ValueError naming the first bad one (row, column).
inline void require_finite(const double* data, std::size_t rows, std::size_t cols, const char* what) {
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c)
      if (!std::isfinite(data[r * cols + c]))
        detail::fail(what, " is not finite at row ", r, ", column ", c, " (", data[r * cols + c], ")");
}

/// Feature indices: a C-contiguous array of one integer dtype, read with its own type so that a
/// negative index is reported as such. Floating-point, bool and other dtypes are a TypeError.
class index_array {
 public:
  index_array(const py::handle& obj, const char* what) : what_(what) {
    py::array any = py::array::ensure(obj);
    if (!any) throw py::type_error(std::string(what) + " must be an array of feature indices");
    const char kind = any.dtype().kind();
    if (kind != 'i' && kind != 'u')
      throw py::type_error(std::string(what) + " must hold integer feature indices, got dtype " +
                           py::str(any.dtype()).cast<std::string>());
    array_ = py::array::ensure(any, py::array::c_style);
    if (array_.dtype().kind() == 'u') {
      if (array_.itemsize() == 4) reader_ = &index_array::read<std::uint32_t>;
      else if (array_.itemsize() == 8) reader_ = &index_array::read<std::uint64_t>;
      else if (array_.itemsize() == 2) reader_ = &index_array::read<std::uint16_t>;
      else reader_ = &index_array::read<std::uint8_t>;
    } else {
      if (array_.itemsize() == 8) reader_ = &index_array::read<std::int64_t>;
      else if (array_.itemsize() == 4) reader_ = &index_array::read<std::int32_t>;
      else if (array_.itemsize() == 2) reader_ = &index_array::read<std::int16_t>;
      else reader_ = &index_array::read<std::int8_t>;
    }
  }
  int ndim() const { return static_cast<int>(array_.ndim()); }
  /// Rows of a 2-D array (1 for a 1-D array).
  std::size_t rows() const { return ndim() == 2 ? static_cast<std::size_t>(array_.shape(0)) : 1; }
  /// Active indices per row.
  std::size_t width() const { return static_cast<std::size_t>(array_.shape(ndim() - 1)); }
  void require_ndim(int ndim) const {
    if (this->ndim() != ndim)
      throw py::value_error(std::string(what_) + " must have " + std::to_string(ndim) +
                            (ndim == 1 ? " dimension (the active feature indices)" : " dimensions (one row of active indices per step)") +
                            ", got " + std::to_string(this->ndim()));
  }
  /// Row r into phi (dimension set by the caller): throws, naming the index, on a bad or repeated one.
  void row(std::size_t r, sparse_features& phi) const { (this->*reader_)(r, phi); }
  const py::array& array() const { return array_; }

 private:
  template <class T>
  void read(std::size_t r, sparse_features& phi) const {
    const T* first = static_cast<const T*>(array_.data()) + r * width();
    phi.assign(first, first + width());
  }
  const char* what_;
  py::array array_;
  void (index_array::*reader_)(std::size_t, sparse_features&) const = nullptr;
};

/// A new 1-D array holding the values of a contiguous container (std::vector, std::array, an Eigen
/// vector), as Out (default: the container's own value type).
template <class Out = void, class Container>
auto array_of(const Container& values) {
  using value = std::decay_t<decltype(*values.data())>;
  using out_type = std::conditional_t<std::is_void_v<Out>, value, Out>;
  py::array_t<out_type> out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.data(), values.data() + values.size(), out.mutable_data());
  return out;
}

/// A new row-major 2-D float64 array holding an Eigen matrix (any storage order).
template <class Derived>
py::array_t<double> rows_of(const Eigen::MatrixBase<Derived>& m) {
  py::array_t<double> out({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(out.mutable_data(), m.rows(),
                                                                                    m.cols()) = m.template cast<double>();
  return out;
}

/// A numpy array over memory the object `owner` holds; it keeps owner alive while it exists.
template <class T>
py::array view_of(const py::object& owner, const T* data, std::vector<py::ssize_t> shape,
                  std::vector<py::ssize_t> strides, bool writable) {
  py::array out(py::dtype::of<T>(), std::move(shape), std::move(strides), data, owner);
  if (!writable) out.attr("flags").attr("writeable") = false;
  return out;
}

/// The numpy dtype of a scalar type, for repr and properties.
template <class Scalar>
py::dtype dtype_of() {
  return py::dtype::of<Scalar>();
}

/// Runs f with the GIL released and `mutex` held: C++ work on one object, which other Python threads may
/// use meanwhile (they wait for the lock; threads on other objects run in parallel).
template <class F>
auto without_gil(std::mutex& mutex, F&& f) {
  py::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(mutex);
  return f();
}

}  // namespace nexting::python
