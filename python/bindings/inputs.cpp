// What every entry point of the module reads from Python goes through here: real numbers of an
// exact shape (actions, commands, controller returns, the fields of Measurement, References
// and ControlOutput), the busy flag of an object stepped from one thread at a time, and the
// TypeError of an object made without __init__.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <typeindex>
#include <vector>

#include "bindings.hpp"

namespace quadforce::python {

std::string shape_text(const Shape& shape) {
  std::string text = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    text += (i == 0 ? "" : ", ") + std::to_string(shape[i]);
  }
  return text + (shape.size() == 1 ? ",)" : ")");
}

namespace {

std::string type_name(py::handle value) { return py::str(py::type::of(value).attr("__name__")); }

/// A short repr of a value for a message: at most 40 characters of it.
std::string short_repr(py::handle value) {
  std::string text = py::repr(value);
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

/// What `shapes` expect, in words: "4 real numbers", "real numbers of shape (8, 4)".
std::string expected_text(const std::vector<Shape>& shapes) {
  std::string text;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    const Shape& s = shapes[i];
    text += i == 0 ? "" : " or ";
    if (s.empty()) {
      text += "a real number";
    } else if (s.size() == 1 && shapes.size() == 1) {
      text += std::to_string(s[0]) + " real numbers";
    } else {
      text += (i == 0 ? "real numbers of shape " : "") + shape_text(s);
    }
  }
  return text;
}

/// numpy's module objects the checks use, imported once.
struct Numpy {
  py::object ndarray, generic;
  py::object real_abc;  // numbers.Real
  py::object mapping_abc;  // collections.abc.Mapping
  static const Numpy& get() {
    static const Numpy* numpy = [] {
      auto* n = new Numpy;  // never freed: it lives as long as the interpreter
      const py::module_ np = py::module_::import("numpy");
      n->ndarray = np.attr("ndarray");
      n->generic = np.attr("generic");
      n->real_abc = py::module_::import("numbers").attr("Real");
      n->mapping_abc = py::module_::import("collections.abc").attr("Mapping");
      return n;
    }();
    return *numpy;
  }
};

/// A numpy dtype kind that holds real numbers: float, signed and unsigned integers. Not bool
/// ('b'), complex ('c'), datetime ('M'), timedelta ('m'), strings, bytes, void or objects.
bool real_kind(char kind) { return kind == 'f' || kind == 'i' || kind == 'u'; }

char kind_of(py::handle has_dtype) {
  return py::str(has_dtype.attr("dtype").attr("kind")).cast<std::string>().at(0);
}

/// Whether `value` is one real number: a Python int (not a bool) or float, a numpy scalar of
/// a real kind, or another numbers.Real (fractions.Fraction). Not a bool, complex, str,
/// datetime or timedelta (numpy's timedelta64 calls itself an integer: refused by its kind).
bool is_real_scalar(py::handle value) {
  PyObject* p = value.ptr();
  if (PyFloat_Check(p)) return true;
  if (PyBool_Check(p)) return false;
  if (PyLong_Check(p)) return true;
  const Numpy& np = Numpy::get();
  if (py::isinstance(value, np.generic)) return real_kind(kind_of(value));
  if (py::isinstance(value, np.ndarray)) return false;
  return PyObject_IsInstance(p, np.real_abc.ptr()) == 1;
}

/// Reads a nested value of real numbers into row-major values, learning its shape as it
/// goes: each level's length must be the same throughout and every number at the same depth
/// (no ragged lists), and no level may be longer than the longest that the accepted shapes
/// allow there (an endless iterator stops there). Messages are built only when one is raised.
class Reader {
 public:
  Reader(const std::vector<Shape>& shapes, const std::string& what, const std::string& expected)
      : shapes_(shapes), what_(what), expected_given_(expected) {
    std::size_t most = 1;
    for (const Shape& s : shapes) {
      if (s.size() > max_dims_.size()) max_dims_.resize(s.size(), 0);
      for (std::size_t d = 0; d < s.size(); ++d) max_dims_[d] = std::max(max_dims_[d], s[d]);
      std::size_t count = 1;
      for (std::size_t d : s) count *= d;
      most = std::max(most, count);
    }
    values_.reserve(most);
  }

  void read(py::handle value, std::size_t depth) {
    if (is_real_scalar(value)) {
      if (depth == 0) scalar_type_ = type_name(value);
      leaf_at(depth);
      const double x = PyFloat_AsDouble(value.ptr());
      if (x == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        throw py::value_error(path() + ": " + short_repr(value) + " is not representable as a float64");
      }
      values_.push_back(x);
      return;
    }
    const bool array = py::isinstance(value, Numpy::get().ndarray);
    if (array) {
      const char kind = kind_of(value);
      if (real_kind(kind)) {
        read_array(py::reinterpret_borrow<py::array>(value), depth);
        return;
      }
      if (kind != 'O') {
        throw py::type_error(path() + ": expected " + (depth == 0 ? expected() : "real numbers") +
                             ", got a numpy array of dtype " + std::string(py::str(value.attr("dtype"))));
      }
      if (py::reinterpret_borrow<py::array>(value).ndim() == 0) {  // one object
        read(value.attr("item")(), depth);
        return;
      }
    }
    const bool container = array || iterable(value);
    if (container && depth >= max_dims_.size()) {  // a shape error, like an array's
      throw py::value_error(what_ + ": expected " + expected() + ", got a " + type_name(value) +
                            " nested deeper, at " + index_text());
    }
    if (!container) {
      throw py::type_error(path() + ": expected " + (depth == 0 ? expected() : "a real number") +
                           ", got " + type_name(value) +
                           (py::isinstance<py::str>(value) ? " " + short_repr(value) : ""));
    }
    // A container (an object array's elements, one by one, as a nested list's).
    const std::size_t limit = max_dims_[depth];
    PyObject* p = value.ptr();
    if (PyList_CheckExact(p) || PyTuple_CheckExact(p)) {  // the usual case, without an iterator
      const auto size = static_cast<std::size_t>(PySequence_Fast_GET_SIZE(p));
      if (size > limit) {
        throw py::value_error(what_ + ": expected " + expected() + ", got " + std::to_string(size) +
                              " values" + (depth == 0 ? "" : " at " + index_text()));
      }
      PyObject** items = PySequence_Fast_ITEMS(p);
      index_.push_back(0);
      for (; index_.back() < size; ++index_.back()) read(items[index_.back()], depth + 1);
      index_.pop_back();
      dim_at(depth, size);
      return;
    }
    index_.push_back(0);
    for (py::handle item : py::iter(value)) {
      if (index_.back() == limit) {
        index_.pop_back();
        throw py::value_error(what_ + ": expected " + expected() + ", got more than " +
                              std::to_string(limit) + " values" + (depth == 0 ? "" : " at " + index_text()));
      }
      read(item, depth + 1);
      ++index_.back();
    }
    const std::size_t count = index_.back();
    index_.pop_back();
    dim_at(depth, count);
  }

  RealNumbers finish() {
    const std::size_t rank = leaf_depth_.value_or(dims_.size());
    Shape shape;
    for (std::size_t d = 0; d < rank && d < dims_.size() && dims_[d]; ++d) shape.push_back(*dims_[d]);
    if (std::find(shapes_.begin(), shapes_.end(), shape) == shapes_.end()) {
      throw py::value_error(what_ + ": expected " + expected() + ", got " +
                            (scalar_type_.empty() ? "shape " + shape_text(shape) : "one " + scalar_type_));
    }
    return {std::move(values_), std::move(shape)};
  }

 private:
  /// Containers a nested value may be made of: sequences and other iterables (generators),
  /// never a str, bytes, a mapping (it iterates over its keys) or a set (it has no order).
  static bool iterable(py::handle value) {
    PyObject* p = value.ptr();
    if (PyList_Check(p) || PyTuple_Check(p)) return true;
    if (PyUnicode_Check(p) || PyBytes_Check(p) || PyByteArray_Check(p) || PyAnySet_Check(p) ||
        PyDict_Check(p) || PyObject_IsInstance(p, Numpy::get().mapping_abc.ptr()) == 1) {
      return false;
    }
    return py::isinstance<py::iterable>(value);
  }

  /// what[i][j]: the element being read.
  std::string path() const { return what_ + index_text(); }

  /// [i][j]: where the element being read is.
  std::string index_text() const {
    std::string text;
    for (std::size_t i : index_) {
      text.push_back('[');
      text.append(std::to_string(i));
      text.push_back(']');
    }
    return text;
  }

  std::string expected() const {
    return expected_given_.empty() ? expected_text(shapes_) : expected_given_;
  }

  void leaf_at(std::size_t depth) {
    if (!leaf_depth_) leaf_depth_ = depth;
    if (*leaf_depth_ != depth) ragged();
  }

  void dim_at(std::size_t depth, std::size_t count) {
    if (depth >= dims_.size()) dims_.resize(depth + 1);
    if (!dims_[depth]) dims_[depth] = count;
    if (*dims_[depth] != count) ragged();
  }

  void read_array(const py::array& array, std::size_t depth) {
    using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
    const Doubles a = Doubles::ensure(array);
    if (!a) throw py::error_already_set();
    const auto ndim = static_cast<std::size_t>(a.ndim());
    Shape shape;
    for (std::size_t d = 0; d < ndim; ++d) {
      shape.push_back(static_cast<std::size_t>(a.shape(static_cast<py::ssize_t>(d))));
    }
    bool fits = depth + ndim <= max_dims_.size();
    for (std::size_t d = 0; fits && d < ndim; ++d) fits = shape[d] <= max_dims_[depth + d];
    if (!fits) {
      throw py::value_error(what_ + ": expected " + expected() + ", got " +
                            (depth == 0 ? "shape " : "an array of shape ") + shape_text(shape) +
                            (depth == 0 ? "" : " at " + index_text()));
    }
    // Its dimensions are the levels depth .. depth + ndim - 1; its elements the leaves below.
    leaf_at(depth + ndim);
    for (std::size_t d = 0; d < ndim; ++d) dim_at(depth + d, shape[d]);
    values_.insert(values_.end(), a.data(), a.data() + a.size());
  }

  [[noreturn]] void ragged() const {
    throw py::value_error(what_ + ": expected " + expected() +
                          ", got nested values of unequal lengths or depths (at " + index_text() + ")");
  }

  const std::vector<Shape>& shapes_;
  const std::string& what_;
  const std::string& expected_given_;
  std::vector<std::size_t> max_dims_;             // the longest each level may be
  std::vector<std::optional<std::size_t>> dims_;  // each level's length, once read
  std::optional<std::size_t> leaf_depth_;         // the depth of the numbers, once read
  std::vector<std::size_t> index_;                // where the reading is, level by level
  std::vector<double> values_;
  std::string scalar_type_;  // the type of a value that is one number itself
};

}  // namespace

RealNumbers real_numbers(py::handle value, const std::vector<Shape>& shapes,
                         const std::string& what, const std::string& expected) {
  Reader reader(shapes, what, expected);
  reader.read(value, 0);
  return reader.finish();
}

void real_numbers_into(py::handle value, std::span<double> out, const std::string& what,
                       const std::string& expected) {
  PyObject* p = value.ptr();
  if ((PyList_CheckExact(p) || PyTuple_CheckExact(p)) &&
      static_cast<std::size_t>(PySequence_Fast_GET_SIZE(p)) == out.size()) {
    // The usual case, without a Reader: a list or tuple of floats.
    PyObject** items = PySequence_Fast_ITEMS(p);
    std::size_t i = 0;
    for (; i < out.size() && PyFloat_CheckExact(items[i]); ++i) out[i] = PyFloat_AS_DOUBLE(items[i]);
    if (i == out.size()) return;
  }
  static thread_local std::vector<Shape> shapes(1);
  shapes[0].assign(1, out.size());
  const RealNumbers r = real_numbers(value, shapes, what, expected);
  std::copy(r.values.begin(), r.values.end(), out.begin());
}

double real_number(py::handle value, const std::string& what) {
  if (PyFloat_CheckExact(value.ptr())) return PyFloat_AS_DOUBLE(value.ptr());  // the usual case
  return real_numbers(value, {Shape{}}, what).values[0];
}

void require_initialised(py::handle src, const std::type_info& type) {
  if (!src || src.is_none()) return;
  const py::detail::type_info* info = py::detail::get_type_info(std::type_index(type));
  if (info == nullptr || !PyObject_TypeCheck(src.ptr(), info->type)) return;  // not one: load() says
  auto* inst = reinterpret_cast<py::detail::instance*>(src.ptr());
  const py::detail::value_and_holder v_h = inst->get_value_and_holder(info, false);
  if (v_h.inst != nullptr && v_h.holder_constructed()) return;
  const std::string name = py::str(py::type::of(src).attr("__name__"));
  throw py::type_error("quadforce." + name + ": this object was made without __init__ (as by " +
                       name + ".__new__(" + name + ")) and holds no value; use one that " +
                       "quadforce made, or call " + name + "(...)");
}

void bind_inputs(py::module_& m) {
  m.def("_real_array", [](py::handle value, const std::vector<Shape>& shapes, const std::string& what) {
    const RealNumbers r = real_numbers(value, shapes, what);
    py::array_t<double> a(std::vector<py::ssize_t>(r.shape.begin(), r.shape.end()));
    std::copy(r.values.begin(), r.values.end(), a.mutable_data());
    return a;
  }, py::arg("value"), py::arg("shapes"), py::arg("what"),
     "value as a float64 array of one of shapes (tuples), read as every entry point reads "
     "numbers; TypeError / ValueError beginning with `what` otherwise.");
}

BusyGuard::BusyGuard(BusyFlag& flag, const char* what) : flag_(flag) {
  const char* idle = nullptr;
  if (!flag_.user.compare_exchange_strong(idle, what)) {
    // A std::runtime_error: pybind11 raises it as RuntimeError.
    throw std::runtime_error(std::string(what) + ": this object is in use by another thread (" +
                             idle + " runs there); a " + flag_.owner +
                             " is stepped from one thread at a time (give each thread its own)");
  }
}

BusyGuard::~BusyGuard() { flag_.user.store(nullptr); }

}  // namespace quadforce::python
