// quadforce.Simulator (step by step) and the vector environment's C++ core: filled by the lead.
#include "bindings.hpp"

namespace quadforce::python {

void bind_stepping(pybind11::module_&) {}

}  // namespace quadforce::python
