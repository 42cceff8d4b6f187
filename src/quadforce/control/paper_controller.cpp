#include "quadforce/control/paper_controller.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace quadforce {
namespace {

bool finite_non_negative(const PidGains& g) {
  return std::isfinite(g.kp) && std::isfinite(g.ki) && std::isfinite(g.kd) && g.kp >= 0.0 &&
         g.ki >= 0.0 && g.kd >= 0.0 && g.integral_limit > 0.0;
}

}  // namespace

const PaperControllerParams& PaperController::checked_or_throw(const PaperControllerParams& p) {
  if (const char* error = check(p)) throw std::invalid_argument(std::string("PaperController: ") + error);
  return p;
}

const char* PaperController::check(const PaperControllerParams& p) noexcept {
  if (!(p.control_dt_s > 0.0 && std::isfinite(p.control_dt_s))) {
    return "control_dt_s must be a finite number > 0 (s)";
  }
  const FlightControllerModel& m = p.model;
  if (!(m.mass_kg > 0.0 && std::isfinite(m.mass_kg))) return "model.mass_kg must be > 0 (kg)";
  if (!(m.gravity_m_s2 >= 0.0 && std::isfinite(m.gravity_m_s2))) {
    return "model.gravity_m_s2 must be >= 0 (m/s^2)";
  }
  if (!(m.arm_length_m > 0.0 && std::isfinite(m.arm_length_m))) {
    return "model.arm_length_m must be > 0 (m)";
  }
  if (!(m.yaw_moment_coefficient_m > 0.0 && std::isfinite(m.yaw_moment_coefficient_m))) {
    return "model.yaw_moment_coefficient_m must be > 0 (m)";
  }
  const FlightControllerGains& g = p.gains;
  if (!finite_non_negative(g.altitude) || !finite_non_negative(g.roll) ||
      !finite_non_negative(g.pitch) || !finite_non_negative(g.yaw)) {
    return "gains: kp, ki, kd must be finite and >= 0, integral_limit > 0";
  }
  const ForceControlParams& f = p.force_control;
  if (!(f.filter.a > 0.0 && std::isfinite(f.filter.a))) {
    return "force_control.filter.a must be a finite number > 0 (N s^2/m)";
  }
  if (!(f.filter.b >= 0.0 && std::isfinite(f.filter.b) && f.filter.k >= 0.0 &&
        std::isfinite(f.filter.k))) {
    return "force_control.filter.b and .k must be finite numbers >= 0";
  }
  if (!(f.correction_min_m < f.correction_max_m)) {
    return "force_control.correction_min_m must be < correction_max_m (m)";
  }
  if (f.mode == ForceControlMode::kImpedanceReference &&
      !(f.filter.k > 0.0 && f.assumed_stiffness_N_per_m > 0.0)) {
    return "force_control: impedance_reference needs filter.k > 0 and an assumed stiffness > 0";
  }
  if (f.mode == ForceControlMode::kHybrid) {
    const HybridForceParams& h = f.hybrid;
    if (f.engage != EngageMode::kOnContact) {
      return "force_control: hybrid engages on contact only (engage.mode on_contact)";
    }
    if (!(f.assumed_stiffness_N_per_m > 0.0 && std::isfinite(f.assumed_stiffness_N_per_m))) {
      return "force_control: hybrid needs an assumed stiffness > 0 (its estimator's prior, N/m)";
    }
    if (!(g.altitude.kp > 0.0)) {
      return "force_control: hybrid needs the altitude PID's kp > 0 (its residual loop's k_s)";
    }
    if (!(h.residual_time_constant_s > hybrid_derivative_lead_s(g.altitude, g.derivative))) {
      return "force_control.hybrid.residual_time_constant must exceed the lead kd/kp that the "
             "altitude PID's derivative on the error adds (s); or use controller.derivative "
             "measurement";
    }
    if (!(h.search_range_m >= 0.0 && h.braking_distance_m >= 0.0 && h.force_ramp_s >= 0.0 &&
          h.damping_ratio >= 0.0)) {
      return "force_control.hybrid: search_range (m), braking_distance (m), force_ramp (s) and "
             "damping_ratio must be >= 0";
    }
    if (!(h.contact_speed_m_s > 0.0)) {
      return "force_control.hybrid.contact_speed must be > 0 (m/s)";
    }
    if (!(h.contact_speed_m_s <= h.approach_speed_m_s)) {
      return "force_control.hybrid.contact_speed must be <= approach_speed (m/s): the climb "
             "slows down to it";
    }
    if (!(h.residual_time_constant_s > 0.0 && h.estimation_window_s > 0.0)) {
      return "force_control.hybrid: residual_time_constant and estimation_window must be > 0 (s)";
    }
  }
  return nullptr;
}

PaperControllerOrError PaperController::create(const PaperControllerParams& params) noexcept {
  if (const char* error = check(params)) return {std::nullopt, error};
  return {PaperController(params, Checked{}), nullptr};
}

PaperController::PaperController(const PaperControllerParams& params)
    : PaperController(checked_or_throw(params), Checked{}) {}

PaperController::PaperController(const PaperControllerParams& params, Checked) {
  // The controllers' constructors precompute their numbers (the filter's Phi and Gamma).
  const ForceController force(params.force_control, params.control_dt_s, params.gains.altitude,
                              params.model.mass_kg, params.gains.derivative);
  coefficients_ = {force.coefficients(),
                   flight_controller_coefficients(params.gains, params.model)};
  structure_ = closed_loop_structure(params.force_control, params.gains.derivative);
}

void PaperController::update(const ControllerInput& in, double dt_s,
                             ControllerOutput& out) noexcept {
  const ClosedLoopOutput<double> o = closed_loop_law(
      coefficients_, structure_, memory_, in.t_s, flight_signals_of(in), in.f_contact_N,
      in.f_desired_N, dt_s);
  out.z_c_m = o.force.z_c_m;
  out.z_cmd_m = o.force.z_cmd_m;
  out.force_control_engaged = o.force.engaged;
  for (int i = 0; i < 4; ++i) {
    out.U[i] = o.flight.U[i];
    out.rotor_thrust_N[i] = o.flight.rotor_forces_N[i];
  }
}

}  // namespace quadforce
