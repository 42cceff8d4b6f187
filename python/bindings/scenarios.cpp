// quadforce.ScenarioError, quadforce.Scenario and the loaders behind quadforce.scenarios() and
// quadforce.load() (python/quadforce/__init__.py turns a set= dict into the --set texts).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "bindings.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce::python {

namespace {

/// What `quadforce validate` checks: the scenario (the reader, whose last check is
/// check_scenario: every check `run` makes, the controller's included) and its time plan.
Scenario load_checked(const io::ScenarioSource& source, const std::vector<std::string>& overrides) {
  return scenario_errors([&] {
    Scenario s = io::load_scenario(source, overrides);
    (void)tick_plan(s.time);
    return s;
  });
}

}  // namespace

void bind_scenarios(py::module_& m) {
  py::object error = py::register_exception<ScenarioErrorForPython>(m, "ScenarioError", PyExc_ValueError);
  error.attr("__doc__") =
      "A bad scenario, file or override (a ValueError). str(e) is exactly the message the "
      "quadforce CLI prints after 'quadforce: error: ' for the same input: the file or "
      "built-in, the line, the key and what was expected.";

  py::class_<Scenario>(m, "Scenario",
                       "A validated scenario: everything one run needs (vehicle, environment, "
                       "controller, references, times). Made by quadforce.load(); immutable.")
      .def_property_readonly("name", [](const Scenario& s) { return s.name; },
                             "The scenario's name (str).")
      .def_property_readonly("description", [](const Scenario& s) { return s.description; },
                             "One line describing the scenario (str).")
      .def_property_readonly("duration_s", [](const Scenario& s) { return s.time.duration_s; },
                             "Simulated duration (s).")
      .def_property_readonly("physics_dt_s", [](const Scenario& s) { return s.time.physics_dt_s; },
                             "RK4 physics step (s).")
      .def_property_readonly("control_dt_s", [](const Scenario& s) { return s.time.control_dt_s; },
                             "Control period (s): a controller is called once per period.")
      .def_property_readonly("output_dt_s", [](const Scenario& s) { return s.time.output_dt_s; },
                             "Trajectory sample period (s): one trajectory row per period.")
      .def_property_readonly("controller_kind", [](const Scenario& s) { return s.controller_kind; },
                             "The scenario's controller.kind ('paper' is the paper's controller).")
      .def_property_readonly(
          "controller_params",
          [](const Scenario& s) {
            py::dict d;
            for (const auto& [name, value] : s.controller_params.values()) d[py::str(name)] = value;
            return d;
          },
          "The values of the parameters of the scenario's controller kind (controller.params), "
          "a dict name -> float (a new dict each time); {} for 'paper', which has none.")
      .def("to_yaml", [](const Scenario& s) { return io::scenario_to_yaml(s); },
           "The fully resolved scenario as YAML text: every key with its value, numbers in their "
           "shortest exact form, so that loading it again gives the same scenario (what the CLI "
           "writes as scenario.yaml).")
      .def("__eq__", [](const Scenario& a, const Scenario& b) {
             return io::scenario_to_yaml(a) == io::scenario_to_yaml(b);
           }, py::is_operator(),
           "Two scenarios are equal when their resolved texts (to_yaml()) are.")
      .def(py::pickle(
          [](const Scenario& s) { return py::make_tuple(io::scenario_to_yaml(s)); },
          [](const py::tuple& state) {
            if (state.size() != 1 || !py::isinstance<py::str>(state[0])) {
              throw py::value_error("Scenario: a pickled scenario is (its to_yaml() text,)");
            }
            const std::string text = state[0].cast<std::string>();
            return load_checked(io::ScenarioSource{"a pickled scenario", text, ""}, {});
          }))
      .def("__repr__", [](const Scenario& s) {
        return py::str("<quadforce.Scenario '{}': {} s>").format(s.name, s.time.duration_s);
      });

  m.def("_scenarios", [] {
    std::vector<std::string> names;
    for (const io::BuiltinScenario& b : io::builtin_scenarios()) names.push_back(b.name);
    return names;
  }, "The built-in scenarios' names, sorted.");

  m.def("_load", [](const std::string& name_or_path, const std::vector<std::string>& overrides) {
    const io::ScenarioSource source = scenario_errors([&] { return io::resolve_scenario_source(name_or_path); });
    return load_checked(source, overrides);
  }, py::arg("name_or_path"), py::arg("overrides"),
     "A built-in name or a YAML file, with `key=value` overrides as the CLI's --set takes them.");

  m.def("_reload", [](const Scenario& scenario, const std::vector<std::string>& overrides) {
    const io::ScenarioSource source{"scenario " + scenario.name, io::scenario_to_yaml(scenario),
                                    scenario.name};
    return load_checked(source, overrides);
  }, py::arg("scenario"), py::arg("overrides"),
     "A scenario's resolved text loaded again with `key=value` overrides.");
}

}  // namespace quadforce::python
