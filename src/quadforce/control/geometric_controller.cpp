#include "quadforce/control/geometric_controller.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "quadforce/control/paper_controller.hpp"

namespace quadforce {
namespace {

bool positive(double v) { return v > 0.0 && std::isfinite(v); }

/// The force loop's checks are the paper controller's (the same keys and rules): its model, the
/// altitude PID that the hybrid mode reads replaced by the geometric law's spring and damper
/// along n (m kp = k_x, m kd = k_v; the damping acts on the velocity: no derivative lead).
PaperControllerParams force_loop_params(const GeometricControllerParams& p) {
  PaperControllerParams q;
  q.model = p.model.flight;
  q.force_control = p.force_control;
  q.control_dt_s = p.control_dt_s;
  q.gains.derivative = DerivativeSource::kMeasurement;
  const double m = p.model.flight.mass_kg;
  q.gains.altitude = PidGains{p.gains.k_x_N_per_m / m, 0.0, p.gains.k_v_N_s_per_m / m};
  return q;
}

}  // namespace

GeometricCoefficients<double> geometric_coefficients(const GeometricGains& gains,
                                                     const GeometricControllerModel& model) {
  GeometricCoefficients<double> c{};
  c.k_x = gains.k_x_N_per_m;
  c.k_v = gains.k_v_N_s_per_m;
  c.k_R = gains.k_R_Nm_per_rad;
  c.k_Omega = gains.k_Omega_Nm_s_per_rad;
  c.mass_kg = model.flight.mass_kg;
  c.gravity_m_s2 = model.flight.gravity_m_s2;
  for (int i = 0; i < 3; ++i) {
    c.inertia_kg_m2[i] = model.inertia_kg_m2[i];
    c.tool_offset_B_m[i] = model.flight.tool_offset_B_m[i];
  }
  c.cos_max_tilt = std::cos(gains.max_tilt_rad);
  c.sin_max_tilt = std::sin(gains.max_tilt_rad);
  // The rotor allocation is the flight controller's: its C_R columns (eq. 2), not a second one.
  const FlightControllerCoefficients<double> flight =
      flight_controller_coefficients(FlightControllerGains{}, model.flight);
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i) c.rotor_matrix_columns[j][i] = flight.rotor_matrix_columns[j][i];
  }
  return c;
}

GeometricControllerIssue GeometricController::diagnose(
    const GeometricControllerParams& p) noexcept {
  const GeometricGains& g = p.gains;
  if (!positive(g.k_x_N_per_m)) return {"controller.params.k_x", "expected a finite number > 0 (N/m)"};
  if (!positive(g.k_v_N_s_per_m)) {
    return {"controller.params.k_v", "expected a finite number > 0 (N s/m)"};
  }
  if (!positive(g.k_R_Nm_per_rad)) {
    return {"controller.params.k_r", "expected a finite number > 0 (N m/rad)"};
  }
  if (!positive(g.k_Omega_Nm_s_per_rad)) {
    return {"controller.params.k_omega", "expected a finite number > 0 (N m s/rad)"};
  }
  if (!(g.max_tilt_rad > 0.0 && g.max_tilt_rad < kPi / 2.0)) {
    return {"controller.params.max_tilt", "expected a tilt in (0, pi/2) (rad)"};
  }
  for (double J : p.model.inertia_kg_m2) {
    if (!positive(J)) return {"vehicle.inertia", "expected finite numbers > 0 (kg m^2)"};
  }
  if (!(p.model.flight.gravity_m_s2 > 0.0 && std::isfinite(p.model.flight.gravity_m_s2))) {
    return {"gravity", "expected > 0 with controller.kind geometric (its thrust direction "
                       "holds m g e3, m/s^2)"};
  }
  for (double r : p.model.flight.tool_offset_B_m) {
    if (!std::isfinite(r)) return {"vehicle.tool_offset", "expected finite numbers (m)"};
  }
  const double* n = p.model.flight.surface_normal_W;
  const double n_norm = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (!(std::abs(n_norm - 1.0) < 1e-9)) {
    return {"environment.surface.normal", "expected a unit vector (the force loop acts along it)"};
  }
  const PaperControllerIssue force = PaperController::diagnose(force_loop_params(p));
  if (force) return {force.key, force.text};
  return {};
}

GeometricLoopCoefficients<double> geometric_loop_coefficients(const GeometricControllerParams& p) {
  if (const GeometricControllerIssue issue = GeometricController::diagnose(p)) {
    throw std::invalid_argument(std::string(issue.key) + ": " + issue.text);
  }
  const PaperControllerParams q = force_loop_params(p);
  const ForceController force(q.force_control, q.control_dt_s, q.gains.altitude, q.model.mass_kg,
                              q.gains.derivative);
  GeometricLoopCoefficients<double> c{};
  c.law = geometric_coefficients(p.gains, p.model);
  c.force = force.coefficients();
  for (int i = 0; i < 3; ++i) c.normal_W[i] = p.model.flight.surface_normal_W[i];
  return c;
}

GeometricController::GeometricController(const GeometricControllerParams& params)
    : coefficients_(geometric_loop_coefficients(params)),
      structure_{params.force_control.mode, params.force_control.correction_sign,
                 params.force_control.engage} {}

void GeometricController::update(const ControllerInput& in, double dt_s,
                                 ControllerOutput& out) noexcept {
  (void)dt_s;  // the force loop was discretised for the control period at construction
  double x[13];
  flat_state_of(in, x);
  const GeometricLoopSignals<double> s{
      {in.x_ref_m, in.y_ref_m, in.z_ref_m}, in.yaw_ref_rad, in.f_contact_N, in.f_desired_N};
  const GeometricLoopOutput<double> o =
      geometric_loop_law(coefficients_, structure_, memory_, in.t_s, x, s);
  out.z_c_m = o.force.z_c_m;
  out.z_cmd_m = o.force.z_cmd_m;
  out.force_control_engaged = o.force.engaged;
  for (int i = 0; i < 4; ++i) {
    out.U[i] = o.law.U[i];
    out.rotor_thrust_N[i] = o.law.rotor_forces_N[i];
  }
}

}  // namespace quadforce
