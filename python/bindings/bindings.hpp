// The pieces of the extension module quadforce._quadforce (module.cpp) and what they share.
// Each bind_* function adds one concern's classes and functions to the module; the pure-Python
// package python/quadforce/__init__.py builds the public API on top of them.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <atomic>
#include <span>
#include <typeinfo>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "quadforce/control/controller.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/trajectory_columns.hpp"
#include "quadforce/sim/references.hpp"

namespace quadforce::python {

namespace py = pybind11;

/// ScenarioError, Scenario, _scenarios, _load, _reload (scenarios.cpp).
void bind_scenarios(py::module_& m);
/// Measurement, References, ControlOutput, PaperController (controllers.cpp).
void bind_controllers(py::module_& m);
/// _run: a whole run, the built-in controller or a Python one (runs.cpp).
void bind_runs(py::module_& m);
/// The step-by-step simulator and the vector environment's core (stepping_bindings.cpp).
void bind_stepping(py::module_& m);

/// Numbers from Python, and objects used from one thread at a time (inputs.cpp). ------------

/// The dimensions of an array of numbers; empty for one number.
using Shape = std::vector<std::size_t>;

/// "(4,)", "(8, 4)", "()": a shape as numpy prints it.
std::string shape_text(const Shape& shape);

/// Real numbers read from Python, in row-major order, and the shape they came in.
struct RealNumbers {
  std::vector<double> values;
  Shape shape;
};

/// The one reader of numbers that every entry point uses (actions, commands, a controller's
/// return, the fields of Measurement, References and ControlOutput): `value` must hold real
/// numbers in exactly one of `shapes`, as a numpy array of a float or integer dtype, a number,
/// or nested sequences or other iterables of numbers. A number is a Python int or float, a
/// numpy float or integer scalar or another numbers.Real; never a bool, complex, str, bytes,
/// datetime or timedelta. A dict (whose iteration gives its keys) or a set (no order) is not
/// a sequence. An iterable is read no further than the longest accepted length plus one,
/// so an endless one is refused. Non-finite numbers pass: whether they mean something is the
/// caller's to say. TypeError (a wrong kind) or ValueError (a wrong shape or length), each
/// beginning with `what` (or `what`[i] for element i) and saying what was expected: `expected`,
/// or else the shapes in words ("4 real numbers").
RealNumbers real_numbers(py::handle value, const std::vector<Shape>& shapes,
                         const std::string& what, const std::string& expected = {});

/// real_numbers() of the one shape (out.size(),), into `out`; a list or tuple of floats is
/// read without allocating.
void real_numbers_into(py::handle value, std::span<double> out, const std::string& what,
                       const std::string& expected = {});

/// One real number, as real_numbers() reads it.
double real_number(py::handle value, const std::string& what);

/// Who uses an object now: an object stepped from Python (Simulator, VectorEnv) has one, and
/// each of its methods holds it through a BusyGuard. A VectorEnv steps without the GIL, so a
/// second thread could otherwise step it, or reset it, in the middle of a step.
struct BusyFlag {
  explicit BusyFlag(const char* owner_name) : owner(owner_name) {}
  const char* owner;                       ///< the class, for the message: "VectorEnv"
  std::atomic<const char*> user{nullptr};  ///< the method running now, or null
};

/// Holds a BusyFlag for a method's duration; RuntimeError, naming both methods, when another
/// holds it: another thread's call, while a VectorEnv steps without the GIL.
class BusyGuard {
 public:
  BusyGuard(BusyFlag& flag, const char* what);
  ~BusyGuard();
  BusyGuard(const BusyGuard&) = delete;
  BusyGuard& operator=(const BusyGuard&) = delete;

 private:
  BusyFlag& flag_;
};

/// _real_array: real_numbers() for the package's Python code (inputs.cpp).
void bind_inputs(py::module_& m);

/// Thrown by the bindings for a bad scenario or override; the module translates it into the
/// Python exception quadforce.ScenarioError (a ValueError) with the same message.
class ScenarioErrorForPython : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs f() and turns what the CLI reports as a bad input (io::ScenarioError, std::invalid_argument:
/// the scenario reader, the time plan, the controller registry and the controllers' checks)
/// into ScenarioErrorForPython, its what() unchanged: the text the CLI prints after
/// "quadforce: error: ".
template <class F>
decltype(auto) scenario_errors(F&& f) {
  try {
    return std::forward<F>(f)();
  } catch (const io::ScenarioError& e) {
    throw ScenarioErrorForPython(e.what());
  } catch (const std::invalid_argument& e) {
    throw ScenarioErrorForPython(e.what());
  }
}

/// The references a controller is given at one update (Python: quadforce.References): the
/// core's, with its conversions set_references and references_of (sim/references.hpp).
using ReferencesValues = ReferenceSignals<double>;

/// `in` with the references of `r`.
inline ControllerInput with_references(ControllerInput in, const ReferencesValues& r) {
  set_references(r, in);
  return in;
}

/// The structured dtype of trajectory.npy of `layout`: one float64 field per trajectory column
/// (io::TrajectoryLayout::columns), in order (runs.cpp).
py::dtype trajectory_dtype(const io::TrajectoryLayout& layout);

/// Rows of `layout`'s values, one after the other, as a 1-D array of trajectory_dtype(layout)
/// that owns the vector (no copy; runs.cpp).
py::array trajectory_array(std::vector<double> values, const io::TrajectoryLayout& layout);

/// quadforce.Measurement is a ControllerInput (its measured part is what Python sees);
/// quadforce.ControlOutput is a ControllerOutput. Python objects of both, by copy.
inline py::object measurement_object(const ControllerInput& in) { return py::cast(in); }
inline py::object references_object(const ControllerInput& in) { return py::cast(references_of(in)); }

}  // namespace quadforce::python

/// Makes every load of a bound class T from Python (self of its methods and properties, an
/// argument, py::cast) raise TypeError when the object was made by T.__new__(T) without
/// __init__: pybind11 would otherwise hand out fresh, unconstructed memory for it. Used once
/// per bound class, before its first binding (bindings.hpp for the shared classes, each .cpp
/// for its own).
#define QUADFORCE_CHECKED_CLASS(T)                                                      \
  namespace pybind11::detail {                                                          \
  template <>                                                                           \
  class type_caster<T> : public type_caster_base<T> {                                   \
   public:                                                                              \
    bool load(handle src, bool convert) {                                               \
      ::quadforce::python::require_initialised(src, typeid(T));                         \
      return type_caster_base<T>::load(src, convert);                                   \
    }                                                                                   \
  };                                                                                    \
  }

namespace quadforce::python {
/// The check of QUADFORCE_CHECKED_CLASS: TypeError when `src` is an instance of the bound class
/// `type` whose value was never constructed (inputs.cpp).
void require_initialised(pybind11::handle src, const std::type_info& type);
}  // namespace quadforce::python

QUADFORCE_CHECKED_CLASS(quadforce::Scenario)
QUADFORCE_CHECKED_CLASS(quadforce::ControllerInput)
QUADFORCE_CHECKED_CLASS(quadforce::ControllerOutput)
QUADFORCE_CHECKED_CLASS(quadforce::python::ReferencesValues)
