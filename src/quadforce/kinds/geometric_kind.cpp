// The built-in kind "geometric": the SE(3) tracking controller of Lee, Leok and McClamroch
// (CDC 2010) with the paper's force loop along the surface normal
// (control/geometric_controller.hpp, docs/controllers.md#geometric-controller-se3). Its gains
// are its own parameters (controller.params); its vehicle model is the scenario's vehicle and
// gravity, the point it tracks the tool (vehicle.tool_offset), its surface normal
// environment.surface.normal; its force loop the scenario's
// force_control. It runs in SIMD lanes (a compiled law, like the paper kind's). Compiled with
// the engine's flags (-Wno-psabi): it instantiates the engine's loops.
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "quadforce/control/geometric_controller.hpp"
#include "quadforce/engine/compiled_law_of.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/kinds/paper_controller_params.hpp"

namespace quadforce {
namespace {

const double kInf = std::numeric_limits<double>::infinity();

/// The kind's parameters. Defaults: GeometricGains{} (the paper's vehicle, m = 1 kg,
/// J_xx = J_yy = 0.0128 kg m^2; the derivation is in GeometricGains' comment and the docs).
ControllerParamTable geometric_params() {
  const GeometricGains d;
  return {
      {"k_x", "N/m", d.k_x_N_per_m, 0.0, kInf, true, false,
       "position gain k_x: F_d = -k_x e_x - k_v e_v + m g e3 (default m w^2, w = 4 rad/s, m = 1 kg)"},
      {"k_v", "N s/m", d.k_v_N_s_per_m, 0.0, kInf, true, false,
       "velocity gain k_v (default 2 zeta m w, zeta = 1: critically damped with k_x)"},
      {"k_r", "N m/rad", d.k_R_Nm_per_rad, 0.0, kInf, true, false,
       "attitude gain k_R on e_R = vee(R_d^T R - R^T R_d)/2 (default J_xx w_R^2, w_R = 20 rad/s)"},
      {"k_omega", "N m s/rad", d.k_Omega_Nm_s_per_rad, 0.0, kInf, true, false,
       "angular-rate gain k_Omega (default 2 zeta_R J_xx w_R, zeta_R = 1)"},
      {"max_tilt", "rad", d.max_tilt_rad, 0.0, 1.5707963267948966, true, true,
       "largest angle of the thrust direction b3_d to the vertical; default 0.6 rad holds a "
       "wall push up to m g tan(0.6) = 6.7 N for 1 kg"},
  };
}

/// The controller's parameters of a scenario. Throws std::invalid_argument naming
/// controller.params.NAME where the scenario holds no value (a file's always does).
GeometricControllerParams geometric_controller_params(const Scenario& s) {
  GeometricControllerParams p;
  const ControllerParamValues& v = s.controller_params;
  p.gains.k_x_N_per_m = v.at("k_x");
  p.gains.k_v_N_s_per_m = v.at("k_v");
  p.gains.k_R_Nm_per_rad = v.at("k_r");
  p.gains.k_Omega_Nm_s_per_rad = v.at("k_omega");
  p.gains.max_tilt_rad = v.at("max_tilt");
  // What the paper's controller knows of the vehicle, the tool and the surface, and J.
  p.model.flight = paper_controller_params(s).model;
  for (int i = 0; i < 3; ++i) p.model.inertia_kg_m2[i] = s.plant.vehicle.inertia_kg_m2[i];
  p.force_control = s.force_control;
  p.control_dt_s = s.time.control_dt_s;
  return p;
}


bool same(const PidGains& a, const PidGains& b) {
  return a.kp == b.kp && a.ki == b.ki && a.kd == b.kd && a.integral_limit == b.integral_limit;
}

/// The keys of the paper kind that this kind does not read (refused, not ignored), then the
/// controller's own checks.
std::optional<ScenarioIssue> check_geometric(const Scenario& s) {
  const FlightControllerGains d;
  const char* const paper_only =
      "the paper kind's gain; controller.kind geometric reads its gains from controller.params "
      "(k_x, k_v, k_r, k_omega, max_tilt): leave it out";
  if (!same(s.gains.altitude, d.altitude)) return ScenarioIssue{"controller.altitude", paper_only};
  if (!same(s.gains.roll, d.roll)) return ScenarioIssue{"controller.roll", paper_only};
  if (!same(s.gains.pitch, d.pitch)) return ScenarioIssue{"controller.pitch", paper_only};
  if (!same(s.gains.yaw, d.yaw)) return ScenarioIssue{"controller.yaw", paper_only};
  if (s.gains.derivative != d.derivative) {
    return ScenarioIssue{"controller.derivative",
                         "the paper kind's PID derivative source; controller.kind geometric "
                         "damps on the measured velocity and rates: leave it out"};
  }
  const char* const attitude =
      "controller.kind geometric sets the attitude itself from references.x, .y, .z and .yaw: "
      "leave it out";
  if (s.references.roll_rad.is_set()) return ScenarioIssue{"references.roll", attitude};
  if (s.references.pitch_rad.is_set()) return ScenarioIssue{"references.pitch", attitude};
  GeometricControllerParams p;
  try {
    p = geometric_controller_params(s);
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    const std::size_t colon = message.find(": ");
    return ScenarioIssue{message.substr(0, colon),
                         colon == std::string::npos ? message : message.substr(colon + 2)};
  }
  if (const GeometricControllerIssue issue = GeometricController::diagnose(p)) {
    return ScenarioIssue{issue.key, issue.text};
  }
  return std::nullopt;
}

/// The closed loop as a compiled law (engine/compiled_law_of.hpp).
struct GeometricLaw {
  template <class T>
  using Coefficients = GeometricLoopCoefficients<T>;
  template <class T>
  using Memory = GeometricLoopMemory<T>;
  using Structure = ForceControlStructure;
  static constexpr bool kTakesForceSetpoint = true;

  static Coefficients<double> coefficients(const Scenario& s) {
    return geometric_loop_coefficients(geometric_controller_params(s));
  }
  static Structure structure(const Scenario& s) {
    const ForceControlParams& f = s.force_control;
    return {f.mode, f.correction_sign, f.engage};
  }

  template <class L>
  [[gnu::always_inline]] static engine::LawOutput<L> update(
      const Coefficients<L>& law, const Structure& structure, Memory<L>& memory, const L& t_s,
      const SensedState<L>& m, const engine::ReferenceSignals<L>& r, double dt_s) {
    (void)dt_s;
    const GeometricLoopSignals<L> s{{r.x_m, r.y_m, r.z_m}, r.yaw_rad, m.f_contact_N, r.force_N};
    const GeometricLoopOutput<L> o = geometric_loop_law(law, structure, memory, t_s, m.state, s);
    engine::LawOutput<L> out;
    for (int i = 0; i < 4; ++i) {
      out.rotor_N[i] = o.law.rotor_forces_N[i];
      out.U[i] = o.law.U[i];
    }
    out.z_c_m = o.force.z_c_m;
    out.z_cmd_m = o.force.z_cmd_m;
    out.engaged = o.force.engaged;
    return out;
  }
};

}  // namespace

void register_geometric_kind(ControllerRegistry& registry) {
  ControllerKind geometric;
  geometric.name = "geometric";
  geometric.description =
      "SE(3) geometric tracking (Lee, Leok, McClamroch 2010) of references.x, .y, .z, .yaw, "
      "with the force loop along the surface normal; runs in SIMD lanes";
  geometric.factory = [](const Scenario& s) -> std::unique_ptr<Controller> {
    return std::make_unique<GeometricController>(geometric_controller_params(s));
  };
  geometric.params = geometric_params();
  geometric.check = check_geometric;
  geometric.law = std::make_shared<const engine::CompiledLawOf<GeometricLaw>>("geometric");
  registry.add(std::move(geometric));
}

}  // namespace quadforce
