#pragma once
// What every binding file shares: numpy conversions that use an input in place when it already has the
// right dtype and C layout (and convert it once otherwise), feature-index arrays as sparse_features, and
// the registration functions of each part of the module.

#include <Eigen/Core>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/features/sparse_features.hpp"

namespace nexting::python {

namespace py = pybind11;

/// A non-negative integer argument (a size, a count, a seed). Its caster takes int, numpy integers and
/// anything else with __index__, and refuses a float (never truncated: 0.7 is not 0), a bool, and an
/// integer outside [0, 2^64) with TypeError, as pybind11 does for any argument of the wrong type.
struct count {
  std::uint64_t value = 0;
  operator std::uint64_t() const noexcept { return value; }
};

void bind_features(py::module_& m);
void bind_learn(py::module_& m);
void bind_more_banks(py::module_& m);
void bind_horde(py::module_& m);
void bind_pipeline(py::module_& m);
void bind_more_pipelines(py::module_& m);
void bind_critterbot(py::module_& m);
void bind_live(py::module_& m);
void bind_eval(py::module_& m);
void bind_main_job(py::module_& m);

/// Raises TypeError unless the array holds numbers (bool, integer or floating point).
inline void require_numeric(const py::array& a, const char* what) {
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    throw py::type_error(std::string(what) + " must be a numeric array, got dtype " +
                         py::str(a.dtype()).cast<std::string>());
}

/// The index of the k-th value (C order) of an array of this shape: "k" for one dimension, "(i, j, ...)"
/// for more.
inline std::string position_in(const py::array& a, py::ssize_t k) {
  if (a.ndim() <= 1) return std::to_string(k);
  std::vector<py::ssize_t> index(static_cast<std::size_t>(a.ndim()));
  for (py::ssize_t d = a.ndim() - 1; d >= 0; --d) {
    index[static_cast<std::size_t>(d)] = k % a.shape(d);
    k /= a.shape(d);
  }
  std::string out = "(";
  for (std::size_t d = 0; d < index.size(); ++d) out += (d ? ", " : "") + std::to_string(index[d]);
  return out + ")";
}

/// MemoryError: a C-contiguous copy of a (for `what`) could not be made. pybind11's ensure() returns null
/// and clears numpy's error then; for a numeric array the only cause is its size (a broadcast view of 2^40
/// rows, say), which must not be read as if it were there.
[[noreturn]] inline void fail_to_copy(const char* what, const py::array& a) {
  PyErr_Format(PyExc_MemoryError, "%s: a contiguous copy of its %zd values does not fit in memory", what,
               static_cast<Py_ssize_t>(a.size()));
  throw py::error_already_set();
}

/// Raises ValueError for a finite value of a wider floating-point array that T cannot hold (numpy's cast
/// would make it inf, and the error would then name inf instead of what was given). A long double array
/// is read as long double: read as double first, its 1e400 would already be inf and pass.
template <class T, class Wide>
void require_range_as(const py::array& a, const char* what) {
  const auto wide = py::array_t<Wide, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!wide) return;  // the conversion to T reports it
  const Wide* v = wide.data();
  for (py::ssize_t k = 0; k < wide.size(); ++k)
    if (std::isfinite(v[k]) && !std::isfinite(static_cast<T>(v[k])))
      detail::fail(what, ": ", v[k], " at index ", position_in(wide, k), " is too large for ",
                   sizeof(T) == 4 ? "float32" : "float64");
}
template <class T>
void require_range(const py::array& a, const char* what) {
  if (a.dtype().kind() != 'f' || a.itemsize() <= static_cast<py::ssize_t>(sizeof(T))) return;
  if (a.itemsize() > static_cast<py::ssize_t>(sizeof(double)))
    require_range_as<T, long double>(a, what);
  else
    require_range_as<T, double>(a, what);
}

/// obj as a C-contiguous array of T: the same memory when it already is one, else one converted copy.
template <class T>
py::array_t<T, py::array::c_style> as_array(const py::handle& obj, const char* what) {
  py::array any = py::array::ensure(obj);
  if (!any) throw py::type_error(std::string(what) + " must be array-like");
  require_numeric(any, what);
  if constexpr (std::is_floating_point_v<T>) require_range<T>(any, what);
  auto out = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(any);
  if (!out) fail_to_copy(what, any);  // every numeric dtype converts to T: it was the copy that failed
  return out;
}

/// A copy of the bytes of a bytes-like argument: bytes, bytearray, memoryview or any other object with the
/// buffer protocol (a numpy uint8 array, say); anything else is a TypeError naming `what`. Copied under the
/// GIL, so that what the caller's buffer does afterwards cannot matter.
inline std::string bytes_of(const py::handle& obj, const char* what) {
  if (py::isinstance<py::bytes>(obj)) return obj.cast<std::string>();
  const std::string expected = std::string(what) + " must be bytes-like (bytes, bytearray or memoryview)";
  if (!PyObject_CheckBuffer(obj.ptr())) throw py::type_error(expected + ", got " + Py_TYPE(obj.ptr())->tp_name);
  PyObject* copy = PyBytes_FromObject(obj.ptr());
  if (!copy) {  // a released memoryview, or a buffer that refuses to be exported (BufferError)
    const py::error_already_set error;
    throw py::type_error(expected + ": its buffer could not be read (" + error.what() + ")");
  }
  return py::reinterpret_steal<py::bytes>(copy).cast<std::string>();
}

/// a itself when no Python code can reach its memory (a conversion made for this call), else a copy: for
/// input that is checked whole and then read again without the GIL, while another thread could write it.
template <class Array>
Array private_copy(const py::handle& given, Array a) {
  if (a.ptr() != given.ptr() && a.owndata()) return a;
  std::vector<py::ssize_t> shape(a.shape(), a.shape() + a.ndim());
  return py::reinterpret_steal<Array>(py::array(a.dtype(), shape, a.data()).release());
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

/// As as_array with a shape, never sharing memory with the caller (private_copy).
template <class T>
py::array_t<T, py::array::c_style> as_private_array(const py::handle& obj, const char* what,
                                                    std::initializer_list<long> shape) {
  return private_copy(obj, as_array<T>(obj, what, shape));
}

/// Every value of a float array finite, else ValueError naming the first bad one (row, column).
template <class T>
void require_finite(const T* data, std::size_t rows, std::size_t cols, const char* what) {
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c)
      if (!std::isfinite(data[r * cols + c]))
        detail::fail(what, " is not finite at row ", r, ", column ", c, " (", data[r * cols + c], ")");
}

/// a as a C-contiguous array of its own dtype in the machine's byte order: a '>u2' array is byte-swapped
/// into a copy, never read as if it were native (where its index 1 would be 256).
inline py::array native_c_style(const py::array& a, const char* what) {
  py::array c = py::array::ensure(a, py::array::c_style);
  if (!c) fail_to_copy(what, a);
  if (!c.dtype().attr("isnative").cast<bool>())  // astype raises MemoryError itself
    c = py::array::ensure(c.attr("astype")(c.dtype().attr("newbyteorder")("=")), py::array::c_style);
  return c;
}

/// Calls f(T{}) with the C++ type of an integer array's dtype (int8 ... uint64).
template <class F>
void with_integer_type(const py::array& a, F&& f) {
  const bool is_unsigned = a.dtype().kind() == 'u';
  switch (a.itemsize()) {
    case 1: return is_unsigned ? f(std::uint8_t{}) : f(std::int8_t{});
    case 2: return is_unsigned ? f(std::uint16_t{}) : f(std::int16_t{});
    case 4: return is_unsigned ? f(std::uint32_t{}) : f(std::int32_t{});
    default: return is_unsigned ? f(std::uint64_t{}) : f(std::int64_t{});
  }
}

/// Feature indices: a C-contiguous 1-D array (one φ) or 2-D array (one φ per row) of one integer dtype,
/// read with its own type so that a negative index is reported as such. Floating-point, bool and other
/// dtypes are a TypeError; other numbers of dimensions a ValueError. private_copy: never share the
/// caller's memory (for batches checked whole and then read again without the GIL).
class index_array {
 public:
  index_array(const py::handle& obj, const char* what, bool private_copy = false) : what_(what) {
    py::array any = py::array::ensure(obj);
    if (!any) throw py::type_error(std::string(what) + " must be an array of feature indices");
    const char kind = any.dtype().kind();
    if (kind != 'i' && kind != 'u')
      throw py::type_error(std::string(what) + " must hold integer feature indices, got dtype " +
                           py::str(any.dtype()).cast<std::string>());
    if (any.ndim() != 1 && any.ndim() != 2)
      throw py::value_error(std::string(what) + " must have 1 dimension (the active indices of one phi) or 2 (one "
                            "phi per row), got " + std::to_string(any.ndim()));
    array_ = native_c_style(any, what);
    if (private_copy) array_ = python::private_copy(obj, array_);
    with_integer_type(array_, [&](auto type) { reader_ = &index_array::read<decltype(type)>; });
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

/// An index from a Python integer (int, a numpy integer, anything with __index__): TypeError for anything
/// else (a float is never truncated, a bool is not an index), ValueError naming it when it is negative or
/// not below `limit` (`things` names what it counts: "GVFs"). With a position, it is element k of a list.
inline std::size_t index_from(const py::handle& obj, const std::string& what, std::size_t limit, const char* things,
                              std::optional<std::size_t> position = std::nullopt) {
  const auto wrong_type = [&](const std::string& got) {
    if (position) return py::type_error(what + " must hold integer indices, got " + got + " at position " +
                                        std::to_string(*position));
    return py::type_error(what + " must be an integer, got " + got);
  };
  if (PyBool_Check(obj.ptr()) || py::isinstance(obj, py::module_::import("numpy").attr("bool_")))
    throw wrong_type("a bool");
  PyObject* index = PyNumber_Index(obj.ptr());
  if (index == nullptr) {
    PyErr_Clear();
    throw wrong_type(py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>() + " " +
                     py::repr(obj).cast<std::string>());
  }
  const auto value = py::reinterpret_steal<py::int_>(index);
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
  if (overflow == 0 && v >= 0 && static_cast<unsigned long long>(v) < limit) return static_cast<std::size_t>(v);
  const std::string text = py::str(value).cast<std::string>();
  if (position) detail::fail(what, ": index ", text, " at position ", *position, " is out of range for ", limit, " ", things);
  detail::fail(what, " ", text, " is out of range for ", limit, " ", things);
}

/// A list of indices: a 1-D numpy integer array (each read in its own dtype) or a sequence of integers,
/// each checked as index_from checks one ("what[k]" in messages).
inline std::vector<std::size_t> indices_from(const py::handle& obj, const std::string& what, std::size_t limit,
                                             const char* things) {
  std::vector<std::size_t> out;
  const auto check = [&](auto value, std::size_t k) {
    bool negative = false;
    if constexpr (std::is_signed_v<decltype(value)>) negative = value < 0;
    if (negative || static_cast<std::uint64_t>(value) >= limit)
      detail::fail(what, ": index ", value, " at position ", k, " is out of range for ", limit, " ", things);
    out.push_back(static_cast<std::size_t>(value));
  };
  if (py::isinstance<py::array>(obj)) {
    const auto a = py::reinterpret_borrow<py::array>(obj);
    if (a.ndim() != 1)
      throw py::value_error(what + " must be a 1-D list of indices, got " + std::to_string(a.ndim()) + " dimensions");
    const char kind = a.dtype().kind();
    if (kind == 'i' || kind == 'u') {
      const py::array c = native_c_style(a, what.c_str());
      with_integer_type(c, [&](auto type) {
        const auto* values = static_cast<const decltype(type)*>(c.data());
        for (py::ssize_t k = 0; k < c.shape(0); ++k) check(values[k], static_cast<std::size_t>(k));
      });
      return out;
    }
    if (kind != 'O')
      throw py::type_error(what + " must hold integer indices, got dtype " + py::str(a.dtype()).cast<std::string>());
  } else if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj) || py::isinstance<py::bytes>(obj)) {
    throw py::type_error(what + " must be a list or 1-D array of integer indices, got " +
                         py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>());
  }
  std::size_t k = 0;
  for (const py::handle item : py::iter(obj)) {
    out.push_back(index_from(item, what, limit, things, k));
    ++k;
  }
  return out;
}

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

/// Lets a signal (Ctrl-C) stop a batch that runs without the GIL, at a step boundary: stop(), called
/// between steps, takes the GIL at most every 50 ms and runs Python's signal handlers. When one raises
/// (KeyboardInterrupt), the batch stops there; after it, with the GIL, raise_stopped() raises that
/// exception with `steps_applied` and `partial_result` set on it. Python runs handlers in the main thread
/// only, so a batch in another thread never takes the GIL for them. Make it with the GIL held.
class signal_check {
 public:
  signal_check() {
    const py::module_ threading = py::module_::import("threading");
    main_ = threading.attr("current_thread")().is(threading.attr("main_thread")());
  }

  /// True when a signal handler raised: take no more steps. Call without the GIL.
  bool stop() {
    if (!main_) return false;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(50)) return false;
    last_ = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() == 0) return false;
    error_.emplace();  // takes the handler's exception
    return true;
  }
  bool stopped() const { return error_.has_value(); }
  /// With the GIL, after a batch that stop() stopped: its exception, carrying what the batch did.
  [[noreturn]] void raise_stopped(std::size_t applied, const py::object& partial) {
    const py::object value = error_->value();
    // an exception that takes no attributes is raised as it is
    if (PyObject_SetAttrString(value.ptr(), "steps_applied", py::int_(applied).ptr()) != 0 ||
        PyObject_SetAttrString(value.ptr(), "partial_result", partial.ptr()) != 0)
      PyErr_Clear();
    throw *error_;
  }

 private:
  bool main_ = false;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  std::optional<py::error_already_set> error_;
};

}  // namespace nexting::python

namespace pybind11::detail {

template <>
struct type_caster<nexting::python::count> {
  PYBIND11_TYPE_CASTER(nexting::python::count, const_name("int"));

  bool load(handle source, bool) {
    if (PyBool_Check(source.ptr()) || PyFloat_Check(source.ptr()) || !PyIndex_Check(source.ptr())) return false;
    const auto index = reinterpret_steal<object>(PyNumber_Index(source.ptr()));
    if (!index) {
      PyErr_Clear();
      return false;
    }
    const unsigned long long v = PyLong_AsUnsignedLongLong(index.ptr());
    if (PyErr_Occurred()) {  // negative or at least 2^64
      PyErr_Clear();
      return false;
    }
    value.value = v;
    return true;
  }

  static handle cast(const nexting::python::count& c, return_value_policy, handle) {
    return PyLong_FromUnsignedLongLong(c.value);
  }
};

}  // namespace pybind11::detail
