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

// One issue: its key, and "KEY: TEXT" made by the compiler (both static).
#define QUADFORCE_ISSUE(key, text) \
  PaperControllerIssue { key, key ": " text, text }

PaperControllerIssue PaperController::diagnose(const PaperControllerParams& p) noexcept {
  if (!(p.control_dt_s > 0.0 && std::isfinite(p.control_dt_s))) {
    return QUADFORCE_ISSUE("control_dt", "expected a finite number > 0 (s)");
  }
  const FlightControllerModel& m = p.model;
  if (!(m.mass_kg > 0.0 && std::isfinite(m.mass_kg))) {
    return QUADFORCE_ISSUE("vehicle.mass", "expected a finite number > 0 (kg)");
  }
  if (!(m.gravity_m_s2 >= 0.0 && std::isfinite(m.gravity_m_s2))) {
    return QUADFORCE_ISSUE("gravity", "expected a finite number >= 0 (m/s^2)");
  }
  if (!(m.arm_length_m > 0.0 && std::isfinite(m.arm_length_m))) {
    return QUADFORCE_ISSUE("vehicle.arm_length", "expected a finite number > 0 (m)");
  }
  if (!(m.yaw_moment_coefficient_m > 0.0 && std::isfinite(m.yaw_moment_coefficient_m))) {
    return QUADFORCE_ISSUE("vehicle.yaw_moment_coefficient", "expected a finite number > 0 (m)");
  }
  const FlightControllerGains& g = p.gains;
#define QUADFORCE_GAINS_TEXT "expected kp, ki, kd finite and >= 0, integral_limit > 0"
  if (!finite_non_negative(g.altitude)) return QUADFORCE_ISSUE("controller.altitude", QUADFORCE_GAINS_TEXT);
  if (!finite_non_negative(g.roll)) return QUADFORCE_ISSUE("controller.roll", QUADFORCE_GAINS_TEXT);
  if (!finite_non_negative(g.pitch)) return QUADFORCE_ISSUE("controller.pitch", QUADFORCE_GAINS_TEXT);
  if (!finite_non_negative(g.yaw)) return QUADFORCE_ISSUE("controller.yaw", QUADFORCE_GAINS_TEXT);
  if (g.position.mode == HorizontalMode::kPosition) {
    if (!finite_non_negative(g.position.gains)) {
      return QUADFORCE_ISSUE("controller.position", QUADFORCE_GAINS_TEXT);
    }
    if (!(g.position.max_tilt_rad > 0.0 && g.position.max_tilt_rad < kPi / 2.0)) {
      return QUADFORCE_ISSUE("controller.position.max_tilt", "expected a tilt in (0, pi/2) (rad)");
    }
    if (!(m.gravity_m_s2 > 0.0)) {
      return QUADFORCE_ISSUE("gravity",
                             "expected > 0 with controller.horizontal position (the loop "
                             "tilts the thrust against g, m/s^2)");
    }
  }
#undef QUADFORCE_GAINS_TEXT
  const ForceControlParams& f = p.force_control;
  if (!(f.filter.a > 0.0 && std::isfinite(f.filter.a))) {
    return QUADFORCE_ISSUE("force_control.filter.a", "expected a finite number > 0 (N s^2/m)");
  }
  if (!(f.filter.b >= 0.0 && std::isfinite(f.filter.b))) {
    return QUADFORCE_ISSUE("force_control.filter.b", "expected a finite number >= 0 (N s/m)");
  }
  if (!(f.filter.k >= 0.0 && std::isfinite(f.filter.k))) {
    return QUADFORCE_ISSUE("force_control.filter.k", "expected a finite number >= 0 (N/m)");
  }
  if (!(f.correction_min_m < f.correction_max_m)) {
    return QUADFORCE_ISSUE("force_control.correction_limits.max", "expected max > min (m)");
  }
  if (f.mode == ForceControlMode::kImpedanceReference && !(f.filter.k > 0.0)) {
    return QUADFORCE_ISSUE("force_control.filter.k",
                           "expected k > 0 with mode impedance_reference (eq. 8 divides by k_eff)");
  }
  if (f.mode == ForceControlMode::kImpedanceReference && !(f.assumed_stiffness_N_per_m > 0.0)) {
    return QUADFORCE_ISSUE("force_control.assumed_ceiling.stiffness",
                           "expected a stiffness > 0 with mode impedance_reference (eq. 8)");
  }
  if (f.mode == ForceControlMode::kHybrid) {
    const HybridForceParams& h = f.hybrid;
    if (f.engage != EngageMode::kOnContact) {
      return QUADFORCE_ISSUE("force_control.engage.mode",
                             "expected on_contact with mode hybrid (it engages on contact only)");
    }
    if (!(f.assumed_stiffness_N_per_m > 0.0 && std::isfinite(f.assumed_stiffness_N_per_m))) {
      return QUADFORCE_ISSUE("force_control.assumed_ceiling.stiffness",
                             "expected a stiffness > 0 with mode hybrid (its estimator's prior, "
                             "N/m)");
    }
    if (!(g.altitude.kp > 0.0)) {
      return QUADFORCE_ISSUE("controller.altitude.kp",
                             "expected kp > 0 with force_control.mode hybrid (its residual "
                             "loop's k_s)");
    }
    if (!(h.residual_time_constant_s > 0.0)) {
      return QUADFORCE_ISSUE("force_control.hybrid.residual_time_constant", "expected > 0 (s)");
    }
    if (!(h.residual_time_constant_s > hybrid_derivative_lead_s(g.altitude, g.derivative))) {
      return QUADFORCE_ISSUE("force_control.hybrid.residual_time_constant",
                             "expected more than the lead kd/kp that the altitude PID's "
                             "derivative on the error adds (controller.altitude.kd / .kp, s); "
                             "or use controller.derivative measurement");
    }
    if (!(h.search_range_m >= 0.0)) {
      return QUADFORCE_ISSUE("force_control.hybrid.search_range", "expected >= 0 (m)");
    }
    if (!(h.braking_distance_m >= 0.0)) {
      return QUADFORCE_ISSUE("force_control.hybrid.braking_distance", "expected >= 0 (m)");
    }
    if (!(h.force_ramp_s >= 0.0)) {
      return QUADFORCE_ISSUE("force_control.hybrid.force_ramp", "expected >= 0 (s)");
    }
    if (!(h.damping_ratio >= 0.0)) {
      return QUADFORCE_ISSUE("force_control.hybrid.damping_ratio", "expected >= 0");
    }
    if (!(h.contact_speed_m_s > 0.0)) {
      return QUADFORCE_ISSUE("force_control.hybrid.contact_speed", "expected > 0 (m/s)");
    }
    if (!(h.contact_speed_m_s <= h.approach_speed_m_s)) {
      return QUADFORCE_ISSUE("force_control.hybrid.contact_speed",
                             "expected at most force_control.hybrid.approach_speed (m/s): the "
                             "climb slows down to it");
    }
    if (!(h.estimation_window_s > 0.0)) {
      return QUADFORCE_ISSUE("force_control.hybrid.estimation_window", "expected > 0 (s)");
    }
  }
  return {};
}

#undef QUADFORCE_ISSUE

const char* PaperController::check(const PaperControllerParams& p) noexcept {
  return diagnose(p).full;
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
                   flight_controller_coefficients(params.gains, params.model),
                   position_loop_coefficients(params.gains.position, params.model.gravity_m_s2),
                   contact_moment_coefficients(params.model)};
  structure_ = closed_loop_structure(params.force_control, params.gains);
}

void PaperController::update(const ControllerInput& in, double dt_s,
                             ControllerOutput& out) noexcept {
  const ClosedLoopOutput<double> o = closed_loop_law(
      coefficients_, structure_, memory_, in.t_s, flight_signals_of(in), position_signals_of(in),
      in.q_WB, in.f_contact_N, in.f_desired_N, dt_s);
  out.z_c_m = o.force.z_c_m;
  out.z_cmd_m = o.force.z_cmd_m;
  out.force_control_engaged = o.force.engaged;
  for (int i = 0; i < 4; ++i) {
    out.U[i] = o.flight.U[i];
    out.rotor_thrust_N[i] = o.flight.rotor_forces_N[i];
  }
}

}  // namespace quadforce
