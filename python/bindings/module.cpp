// The extension module quadforce._quadforce: the C++ half of the Python package quadforce
// (python/quadforce/__init__.py is the other half, and the API users import).
#include <pybind11/pybind11.h>

#include "bindings.hpp"

PYBIND11_MODULE(_quadforce, m) {
  namespace qp = quadforce::python;
  m.doc() = "The C++ core of the quadforce package (import quadforce, not this module).";
  qp::bind_inputs(m);
  qp::bind_scenarios(m);
  qp::bind_controllers(m);
  qp::bind_runs(m);
  qp::bind_stepping(m);
}
