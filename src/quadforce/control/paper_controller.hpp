// The paper's controller (sections 2 and 3, eq. 3-13): the position-based force loop, whose
// admittance filter corrects the altitude reference, around PID altitude and attitude control
// with gravity and tilt compensation and the rotor matrix. Usable alone, for example at 1 kHz
// on a vehicle: it needs no Scenario, does no I/O, and its update neither allocates nor throws.
//
// Inputs (ControllerInput, control/controller.hpp; SI units, world z up, body x forward, y left,
// z up): the altitude p_W_m[2] (m) and its rate v_W_m_s[2] (m/s); the Z-Y-X Euler angles
// (rad, yaw unwrapped) and their rates (rad/s); cos_roll_cos_pitch = R_WB(2,2); the measured
// normal contact force f_contact_N (N, compressive positive); the references z_ref_m (m),
// roll/pitch/yaw_ref_rad (rad) and f_desired_N (N); t_s (s) for time-based engagement.
// Outputs (ControllerOutput): rotor_thrust_N = C_R U (N, eq. 1-2), U = [u_T (N), u_phi,
// u_theta, u_psi (N m)] (eq. 3-4), the force loop's z_c_m and z_cmd_m (m, eq. 12) and whether it
// is engaged. Call update() every control_dt_s, the period the controller was built for.
#pragma once

#include <optional>

#include "quadforce/control/controller.hpp"
#include "quadforce/control/flight_controller.hpp"
#include "quadforce/control/force_controller.hpp"

namespace quadforce {

/// Everything the paper's controller is built from.
struct PaperControllerParams {
  FlightControllerGains gains;       ///< PID gains of z, roll, pitch, yaw (eq. 3, 5, 6)
  FlightControllerModel model;       ///< m, g, l, C as the controller assumes them
  ForceControlParams force_control;  ///< the outer loop (eq. 7-13)
  double control_dt_s = 0.001;       ///< the update period (s); the filter is discretised for it
};

/// The paper's closed loop per lane: its numbers, structure and state.
template <class T>
struct ClosedLoopCoefficients {
  ForceControlCoefficients<T> force;
  FlightControllerCoefficients<T> flight;
  PositionLoopCoefficients<T> position;  ///< read only with HorizontalMode::kPosition
  ContactMomentCoefficients<T> moment;   ///< read only with ContactMoment::kCompensated
};

/// What changes the closed loop's law rather than its numbers (the same in every lane).
struct ClosedLoopStructure {
  ForceControlStructure force;
  DerivativeSource derivative = DerivativeSource::kError;
  HorizontalMode horizontal = HorizontalMode::kAttitude;
  ContactMoment contact_moment = ContactMoment::kIgnored;
  bool operator==(const ClosedLoopStructure&) const = default;
};

/// The closed loop's structure of a force loop and the flight gains (their derivative source
/// and horizontal mode).
inline ClosedLoopStructure closed_loop_structure(const ForceControlParams& force,
                                                 const FlightControllerGains& gains) {
  return {{force.mode, force.correction_sign, force.engage}, gains.derivative,
          gains.position.mode, gains.contact_moment};
}

/// The contact moment's numbers of a controller model.
inline ContactMomentCoefficients<double> contact_moment_coefficients(
    const FlightControllerModel& m) {
  return {{m.tool_offset_B_m[0], m.tool_offset_B_m[1], m.tool_offset_B_m[2]},
          {m.surface_normal_W[0], m.surface_normal_W[1], m.surface_normal_W[2]}};
}

template <class T>
struct ClosedLoopMemory {
  ForceControlMemory<T> force;
  FlightControllerMemory<T> flight;
  PositionLoopMemory<T> position;
};

template <class T>
struct ClosedLoopOutput {
  BasicForceControlOutput<T> force;
  FlightLawOutput<T> flight;
};

/// One update of the force loop (section 3) around the flight controller (section 2) at time
/// t_s: the force loop corrects the scheduled altitude s.z_ref_m (eq. 12, z'_d = z_d + z_c),
/// which the altitude loop then tracks; with HorizontalMode::kPosition the position loop
/// (control/position_loop.hpp) gives the roll and pitch references from p; with
/// ContactMoment::kCompensated the torques gain the contact moment's opposite at the measured
/// attitude q_WB[0..3] (x, y, z, w; control/contact_moment.hpp). Written once for one lane or
/// several; Time: double, or T for lanes at times of their own.
template <class T, class Time = double>
[[gnu::always_inline]] inline ClosedLoopOutput<T> closed_loop_law(
    const ClosedLoopCoefficients<T>& c, const ClosedLoopStructure& structure,
    ClosedLoopMemory<T>& m, const Time& t_s, FlightSignals<T> s, const PositionSignals<T>& p,
    const T* q_WB, const T& f_measured_N, const T& f_desired_N, double dt_s) {
  ClosedLoopOutput<T> out;
  if (structure.horizontal == HorizontalMode::kPosition) {
    const PositionLoopOutput<T> attitude = position_law(c.position, m.position, p, dt_s);
    s.roll_ref_rad = attitude.roll_ref_rad;
    s.pitch_ref_rad = attitude.pitch_ref_rad;
  }
  out.force = force_control_law(c.force, structure.force, m.force, t_s, s.z_ref_m, f_measured_N,
                                f_desired_N, s.z_m, s.z_rate_m_s);
  s.z_ref_m = out.force.z_cmd_m;
  out.flight = flight_control_law(c.flight, structure.derivative, m.flight, s, dt_s);
  if (structure.force.mode == ForceControlMode::kHybrid) {
    // The feed-forward is a vertical force: tilt-compensated like eq. (4), through C_R.
    const T extra_N = out.force.thrust_feedforward_N / s.cos_roll_cos_pitch;
    out.flight.U[0] += extra_N;
    for (int i = 0; i < 4; ++i) out.flight.rotor_forces_N[i] += c.flight.rotor_matrix_columns[0][i] * extra_N;
  }
  if (structure.contact_moment == ContactMoment::kCompensated) {
    const T q[4] = {q_WB[0], q_WB[1], q_WB[2], q_WB[3]};
    T tau_B_Nm[3];
    contact_moment_feedforward(c.moment, q, f_measured_N, tau_B_Nm);
    for (int j = 0; j < 3; ++j) {
      out.flight.U[1 + j] = out.flight.U[1 + j] + tau_B_Nm[j];
      for (int i = 0; i < 4; ++i) {
        out.flight.rotor_forces_N[i] =
            out.flight.rotor_forces_N[i] + c.flight.rotor_matrix_columns[1 + j][i] * tau_B_Nm[j];
      }
    }
  }
  return out;
}

struct PaperControllerOrError;

/// Why a PaperControllerParams cannot make a controller: the scenario key the failing value comes
/// from (as docs/scenario-format.md names it, e.g. "force_control.hybrid.contact_speed") and
/// what it must be. Static strings; `full` is "KEY: TEXT", `text` is what follows "KEY: ".
struct PaperControllerIssue {
  const char* key = nullptr;
  const char* full = nullptr;
  const char* text = nullptr;
  explicit operator bool() const noexcept { return key != nullptr; }
};

/// The paper's controller: closed_loop_law on one lane.
class PaperController final : public Controller {
 public:
  /// Why `params` cannot make a controller, with the scenario key it comes from; empty when
  /// they can. Never throws, never allocates. The scenario checks (kinds/scenario_check.hpp) call
  /// it, so a loader refuses what this constructor would.
  static PaperControllerIssue diagnose(const PaperControllerParams& params) noexcept;
  /// diagnose()'s "KEY: TEXT" message, or nullptr when the parameters can make a controller.
  static const char* check(const PaperControllerParams& params) noexcept;
  /// The non-throwing factory: a controller, or check()'s message.
  static PaperControllerOrError create(const PaperControllerParams& params) noexcept;
  /// Throws std::invalid_argument with check()'s message when the parameters are invalid.
  explicit PaperController(const PaperControllerParams& params);

  void reset() noexcept override { memory_ = {}; }
  void update(const ControllerInput& in, double dt_s, ControllerOutput& out) noexcept override;

  const ClosedLoopCoefficients<double>& coefficients() const { return coefficients_; }
  const ClosedLoopStructure& structure() const { return structure_; }

 private:
  struct Checked {};
  PaperController(const PaperControllerParams& params, Checked);
  static const PaperControllerParams& checked_or_throw(const PaperControllerParams& params);

  ClosedLoopCoefficients<double> coefficients_;
  ClosedLoopStructure structure_;
  ClosedLoopMemory<double> memory_;
};

/// What PaperController::create gives: the controller, or why there is none.
struct PaperControllerOrError {
  std::optional<PaperController> controller;
  const char* error = nullptr;  ///< a static message naming the parameter, when no controller
};

/// The flight law's signals of a controller input (references and measurements).
inline FlightSignals<double> flight_signals_of(const ControllerInput& in) {
  return {in.z_ref_m,         in.roll_ref_rad,     in.pitch_ref_rad,   in.yaw_ref_rad,
          in.p_W_m[2],        in.v_W_m_s[2],       in.roll_rad,        in.pitch_rad,
          in.yaw_rad,         in.roll_rate_rad_s,  in.pitch_rate_rad_s, in.yaw_rate_rad_s,
          in.cos_roll_cos_pitch};
}

/// The position loop's signals of a controller input.
inline PositionSignals<double> position_signals_of(const ControllerInput& in) {
  return {in.x_ref_m, in.y_ref_m, in.p_W_m[0], in.p_W_m[1], in.v_W_m_s[0], in.v_W_m_s[1],
          in.yaw_rad};
}

}  // namespace quadforce
