// quadforce.Measurement, quadforce.References, quadforce.ControlOutput (the C++ controller
// interface's ControllerInput and ControllerOutput, control/controller.hpp) and
// quadforce.PaperController (the paper's controller, control/paper_controller.hpp).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "quadforce/control/paper_controller.hpp"
#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce::python {

namespace {

/// A read-only numpy copy of a fixed-size array: writing into it raises (a copy that accepted
/// writes would silently change nothing).
template <std::size_t N>
py::array_t<double> read_only(const double (&v)[N]) {
  py::array_t<double> a(static_cast<py::ssize_t>(N));
  for (std::size_t i = 0; i < N; ++i) a.mutable_at(static_cast<py::ssize_t>(i)) = v[i];
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

/// Sets v from N real numbers (real_numbers()); TypeError / ValueError naming `what` otherwise.
template <std::size_t N>
void assign(double (&v)[N], py::handle value, const std::string& what) {
  real_numbers_into(value, v, what);
}

double number(py::handle value, const std::string& what) { return real_number(value, what); }

/// One field of a class bound by field tables: its name, docstring, getter and setter.
template <class T>
struct Field {
  const char* name;
  const char* doc;
  std::function<py::object(const T&)> get;
  std::function<void(T&, py::handle, const std::string&)> set;
};

template <class T>
Field<T> scalar(const char* name, double T::*member, const char* doc) {
  return {name, doc, [member](const T& t) -> py::object { return py::float_(t.*member); },
          [member](T& t, py::handle v, const std::string& what) { t.*member = number(v, what); }};
}

template <class T, std::size_t N>
Field<T> vector(const char* name, double (T::*member)[N], const char* doc) {
  return {name, doc, [member](const T& t) -> py::object { return read_only(t.*member); },
          [member](T& t, py::handle v, const std::string& what) { assign(t.*member, v, what); }};
}

/// Keyword arguments of a constructor set by the field table; an unknown name is a TypeError
/// that lists the fields.
template <class T>
void set_fields(T& t, const py::kwargs& kwargs, const std::vector<Field<T>>& fields,
                const char* class_name) {
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    const Field<T>* found = nullptr;
    for (const Field<T>& f : fields) {
      if (name == f.name) found = &f;
    }
    if (found == nullptr) {
      std::string names;
      for (const Field<T>& f : fields) names += (names.empty() ? "" : ", ") + std::string(f.name);
      // repr(): the whole name, a NUL in it escaped (the message is a C string).
      throw py::type_error(std::string(class_name) + ": no field " + std::string(py::repr(key)) +
                           "; the fields are " + names);
    }
    found->set(t, value, std::string(class_name) + "." + name);
  }
}

template <class T>
std::string fields_repr(const T& t, const std::vector<Field<T>>& fields, const char* class_name) {
  std::string text = std::string("quadforce.") + class_name + "(";
  for (std::size_t i = 0; i < fields.size(); ++i) {
    py::object v = fields[i].get(t);
    if (py::isinstance<py::array>(v)) v = v.attr("tolist")();
    text += (i == 0 ? "" : ", ") + std::string(fields[i].name) + "=" + std::string(py::repr(v));
  }
  return text + ")";
}

std::vector<Field<ControllerInput>> measurement_fields() {
  using I = ControllerInput;
  return {
      scalar("t_s", &I::t_s, "Time of the control update (s)."),
      vector("position_W_m", &I::p_W_m, "Centre-of-gravity position in the world frame W, z up (m), shape (3,)."),
      vector("velocity_W_m_s", &I::v_W_m_s, "Centre-of-gravity velocity in W (m/s), shape (3,)."),
      vector("quaternion_WB", &I::q_WB, "Attitude, body B to world W, as a unit quaternion (x, y, z, w), shape (4,)."),
      vector("body_rates_B_rad_s", &I::w_B_rad_s, "Angular velocity of B in W, expressed in B (rad/s), shape (3,): p, q, r."),
      scalar("roll_rad", &I::roll_rad, "Z-Y-X Euler roll angle (rad)."),
      scalar("pitch_rad", &I::pitch_rad, "Z-Y-X Euler pitch angle (rad)."),
      scalar("yaw_rad", &I::yaw_rad, "Z-Y-X Euler yaw angle (rad), unwrapped (continuous over turns)."),
      scalar("roll_rate_rad_s", &I::roll_rate_rad_s, "Roll angle rate (rad/s)."),
      scalar("pitch_rate_rad_s", &I::pitch_rate_rad_s, "Pitch angle rate (rad/s)."),
      scalar("yaw_rate_rad_s", &I::yaw_rate_rad_s, "Yaw angle rate (rad/s)."),
      scalar("cos_roll_cos_pitch", &I::cos_roll_cos_pitch, "cos(roll) cos(pitch) = R_WB(2,2): the cosine of the tilt."),
      scalar("f_contact_N", &I::f_contact_N, "Measured normal contact force, compressive positive (N): f_e."),
      vector("force_W_N", &I::force_W_N, "Measured contact force on the vehicle, in W (N), shape (3,)."),
      vector("torque_B_Nm", &I::torque_B_Nm, "Measured contact torque about the centre of gravity, in B (N m), shape (3,)."),
  };
}

std::vector<Field<ReferencesValues>> references_fields() {
  using R = ReferencesValues;
  return {
      scalar("z_m", &R::z_m, "Altitude reference z_d (m, world z up)."),
      scalar("roll_rad", &R::roll_rad, "Roll reference (rad)."),
      scalar("pitch_rad", &R::pitch_rad, "Pitch reference (rad)."),
      scalar("yaw_rad", &R::yaw_rad, "Yaw reference (rad)."),
      scalar("force_N", &R::force_N, "Desired contact force f_d (N, compressive positive)."),
      scalar("x_m", &R::x_m, "World x reference of the centre of gravity (m; the position loop's)."),
      scalar("y_m", &R::y_m, "World y reference of the centre of gravity (m; the position loop's)."),
  };
}

std::vector<Field<ControllerOutput>> output_fields() {
  using O = ControllerOutput;
  Field<O> engaged{
      "force_control_engaged", "Whether a force loop is engaged (bool; logged).",
      [](const O& o) -> py::object { return py::bool_(o.force_control_engaged); },
      [](O& o, py::handle v, const std::string& what) {
        if (!py::isinstance<py::bool_>(v)) {
          throw py::type_error(what + ": expected True or False, got " +
                               std::string(py::str(py::type::of(v).attr("__name__"))));
        }
        o.force_control_engaged = v.cast<bool>();
      }};
  return {
      vector("rotor_thrust_N", &O::rotor_thrust_N,
             "Rotor thrust commands (F_F, F_B, F_R, F_L) (N), before the rotors' thrust limits, "
             "shape (4,). Read-only copy: assign a whole new value."),
      vector("U", &O::U,
             "The wrench demanded: (u_T (N), u_phi, u_theta, u_psi (N m) about body x, y, z), shape "
             "(4,); logged as u_T..u_psi. NaN (the default): the trajectory shows the wrench that "
             "the rotor commands produce."),
      scalar("z_c_m", &O::z_c_m, "A force loop's correction of the altitude reference (m; logged as z_c)."),
      scalar("z_cmd_m", &O::z_cmd_m,
             "The altitude reference the altitude loop tracks (m; logged as z_cmd). NaN (the "
             "default): z_ref, the scenario's reference."),
      engaged,
  };
}

template <class T, class C>
void bind_fields(C& cls, const std::vector<Field<T>>& fields, bool writable) {
  for (const Field<T>& f : fields) {
    if (writable) {
      auto set = f.set;
      const std::string what = std::string(py::str(cls.attr("__name__"))) + "." + f.name;
      cls.def_property(f.name, f.get,
                       [set, what](T& t, py::handle v) { set(t, v, what); }, f.doc);
    } else {
      cls.def_property_readonly(f.name, f.get, f.doc);
    }
  }
}

/// The paper's controller as a scenario describes it, with the period it was built for.
struct PaperControllerObject {
  PaperController controller;
  double control_dt_s;
};

}  // namespace

}  // namespace quadforce::python

QUADFORCE_CHECKED_CLASS(quadforce::python::PaperControllerObject)

namespace quadforce::python {

void bind_controllers(py::module_& m) {
  static const std::vector<Field<ControllerInput>> measurement_table = measurement_fields();
  static const std::vector<Field<ReferencesValues>> references_table = references_fields();
  static const std::vector<Field<ControllerOutput>> output_table = output_fields();

  py::class_<ControllerInput> meas(
      m, "Measurement",
      "What a controller is given of the vehicle at one control update: the measured state and "
      "the measured contact wrench (SI units; world frame W z up, body frame B x forward, y "
      "left, z up; docs/conventions.md). Read-only; every vector property returns a new numpy "
      "array. Measurement(**fields) makes one (every field defaults to the vehicle at rest at "
      "the origin), e.g. to try a controller offline.");
  meas.def(py::init([](const py::kwargs& kwargs) {
             ControllerInput in;
             set_fields(in, kwargs, measurement_table, "Measurement");
             return in;
           }),
           "Measurement(t_s=0.0, position_W_m=(0, 0, 0), ...): any field by name.");
  bind_fields(meas, measurement_table, false);
  meas.def("__repr__", [](const ControllerInput& in) { return fields_repr(in, measurement_table, "Measurement"); });

  py::class_<ReferencesValues> refs_class(
      m, "References",
      "The scenario's references at one control update (its schedules evaluated at t): z_m "
      "(m), roll_rad, pitch_rad, yaw_rad (rad), force_N (N, compressive positive), x_m, y_m (m). "
      "Read-only; "
      "References(**fields) makes one (fields default to 0).");
  refs_class.def(py::init([](const py::kwargs& kwargs) {
             ReferencesValues r;
             set_fields(r, kwargs, references_table, "References");
             return r;
           }),
           "References(z_m=0.0, roll_rad=0.0, pitch_rad=0.0, yaw_rad=0.0, force_N=0.0, x_m=0.0, "
           "y_m=0.0).");
  bind_fields(refs_class, references_table, false);
  refs_class.def("__repr__", [](const ReferencesValues& r) { return fields_repr(r, references_table, "References"); });

  py::class_<ControllerOutput> out(
      m, "ControlOutput",
      "What a controller returns at one update: the rotor thrust commands and the signals the "
      "trajectory logs (U as u_T..u_psi, z_c, z_cmd, force_control_engaged). Fields can be "
      "assigned (whole values: the array properties return read-only copies).");
  out.def(py::init([](const py::kwargs& kwargs) {
            ControllerOutput o;
            o.z_cmd_m = std::numeric_limits<double>::quiet_NaN();
            set_fields(o, kwargs, output_table, "ControlOutput");
            return o;
          }),
          "ControlOutput(rotor_thrust_N=(0, 0, 0, 0), U=(nan,) * 4, z_c_m=0.0, z_cmd_m=nan, "
          "force_control_engaged=False): NaN U means the wrench of the rotor commands, NaN "
          "z_cmd_m means the scenario's z_ref (what the trajectory then logs).");
  bind_fields(out, output_table, true);
  out.def("__repr__", [](const ControllerOutput& o) { return fields_repr(o, output_table, "ControlOutput"); });

  py::class_<PaperControllerObject>(
      m, "PaperController",
      "The paper's controller (eq. 3-13: PID altitude and attitude with gravity and tilt "
      "compensation, the admittance force loop), built from a scenario's gains, force_control "
      "and vehicle exactly as the built-in runs build it. Call update() once per control "
      "period (scenario.control_dt_s), for example from a Python controller that wraps or "
      "modifies it.")
      .def(py::init([](const Scenario& s) {
             return scenario_errors([&] {
               return PaperControllerObject{PaperController(paper_controller_params(s)),
                                            s.time.control_dt_s};
             });
           }),
           py::arg("scenario"),
           "PaperController(scenario): raises ScenarioError when its parameters cannot make a "
           "controller (the message names the key).")
      .def("reset", [](PaperControllerObject& c) { c.controller.reset(); },
           "Back to the state it was built in (integrators, filter, engagement); run() calls "
           "it before a run when this object is the controller.")
      .def(
          "update",
          [](PaperControllerObject& c, py::handle t, const ControllerInput& measurement,
             const ReferencesValues& refs) {
            const double t_s = real_number(t, "PaperController.update: t_s");
            ControllerInput in = with_references(measurement, refs);
            in.t_s = t_s;
            ControllerOutput o;
            o.z_cmd_m = refs.z_m;
            c.controller.update(in, c.control_dt_s, o);
            return o;
          },
          py::arg("t_s"), py::arg("measurement"), py::arg("references"),
          "update(t_s, measurement, references) -> ControlOutput: one control update at time "
          "t_s (s) of period control_dt_s; advances the controller's memory.")
      .def_property_readonly("control_dt_s", [](const PaperControllerObject& c) { return c.control_dt_s; },
                             "The control period it was built for (s).");
}

}  // namespace quadforce::python
