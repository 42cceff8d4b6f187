// The paper's inner loop (section 2): PID on z, roll, pitch, yaw (eq. 3, 5, 6), thrust with
// gravity and tilt compensation (eq. 4), and the rotor matrix (eq. 1-2).
#pragma once

#include "quadforce/model/math.hpp"
#include "quadforce/control/contact_moment.hpp"
#include "quadforce/control/pid.hpp"
#include "quadforce/control/position_loop.hpp"
#include "quadforce/model/vehicle.hpp"

namespace quadforce {

/// Defaults: the paper's Table 2 (the one place they are written; the scenario schema reads
/// them from here).
struct FlightControllerGains {
  PidGains altitude{30.0, 0.1, 30.0};  ///< u_z (m/s^2) per m of altitude error
  PidGains roll{10.0, 0.0, 4.0};       ///< u_phi (N m) per rad
  PidGains pitch{10.0, 0.0, 4.0};      ///< u_theta (N m) per rad
  PidGains yaw{20.0, 0.0, 4.0};        ///< u_psi (N m) per rad
  DerivativeSource derivative = DerivativeSource::kError;
  /// The horizontal position loop in front of roll and pitch (off: the paper's structure).
  PositionLoopParams position;
  /// The contact moment of an offset tool (control/contact_moment.hpp): met by the attitude
  /// PIDs (the paper) or compensated from the measured force.
  ContactMoment contact_moment = ContactMoment::kIgnored;
};

/// What the controller knows of the vehicle: the paper assumes m, g, l and C exactly.
struct FlightControllerModel {
  double mass_kg = 1.0;
  double gravity_m_s2 = 9.81;
  double arm_length_m = 0.25;
  double yaw_moment_coefficient_m = 0.0383;
  /// The tool point r_B (m, body frame) and the pressed surface's unit normal n_W (world
  /// frame, out of the surface): read only by the contact moment's compensation.
  double tool_offset_B_m[3] = {0.0, 0.0, 0.0};
  double surface_normal_W[3] = {0.0, 0.0, -1.0};
};

/// The flight controller's numbers per lane.
template <class T>
struct FlightControllerCoefficients {
  T mass_kg, gravity_m_s2;
  /// C_R of eq. (2) by columns: column j that of U[j] (u_T .. u_psi), rows F_F, F_B, F_R, F_L.
  T rotor_matrix_columns[4][4];
  PidCoefficients<T> altitude, roll, pitch, yaw;
};

template <class T>
struct FlightControllerMemory {
  PidMemory<T> altitude, roll, pitch, yaw;
};

/// The references and measurements of one update, per lane: altitude (m) and its rate (m/s),
/// Euler angles (rad) and their rates (rad/s).
template <class T>
struct FlightSignals {
  T z_ref_m, roll_ref_rad, pitch_ref_rad, yaw_ref_rad;
  T z_m, z_rate_m_s;
  T roll_rad, pitch_rad, yaw_rad;  ///< yaw unwrapped
  T roll_rate_rad_s, pitch_rate_rad_s, yaw_rate_rad_s;
  T cos_roll_cos_pitch;  ///< R_WB(2,2), the denominator of eq. (4)
};

/// The flight law's output per lane: u_z (m/s^2, eq. 5), U = [u_T (N), u_phi, u_theta, u_psi
/// (N m)] (eq. 3-4) and the rotor commands C_R U (N, eq. 1).
template <class T>
struct FlightLawOutput {
  T u_z_m_s2;
  T U[4];
  T rotor_forces_N[4];
};

/// PID on z, roll, pitch and yaw (eq. 3, 5, 6), eq. (4), and the mixer C_R U (eq. 1), with the
/// products and sums in the order of Eigen's C_R * U. Written once for one lane or several.
template <class T>
[[gnu::always_inline]] inline FlightLawOutput<T> flight_control_law(
    const FlightControllerCoefficients<T>& c, DerivativeSource derivative,
    FlightControllerMemory<T>& m, const FlightSignals<T>& s, double dt_s) {
  const PidStructure plain{derivative, false};
  const PidStructure angle{derivative, true};  // yaw runs through turns
  FlightLawOutput<T> out;
  out.u_z_m_s2 = pid_law(c.altitude, plain, m.altitude, s.z_ref_m, s.z_m, s.z_rate_m_s, dt_s);
  // eq. (4): gravity compensation, and the tilt compensation that keeps the vertical component
  // of thrust at m (u_z + g).
  out.U[0] = c.mass_kg * (out.u_z_m_s2 + c.gravity_m_s2) / s.cos_roll_cos_pitch;
  out.U[1] = pid_law(c.roll, plain, m.roll, s.roll_ref_rad, s.roll_rad, s.roll_rate_rad_s, dt_s);
  out.U[2] = pid_law(c.pitch, plain, m.pitch, s.pitch_ref_rad, s.pitch_rad, s.pitch_rate_rad_s,
                     dt_s);
  out.U[3] = pid_law(c.yaw, angle, m.yaw, s.yaw_ref_rad, s.yaw_rad, s.yaw_rate_rad_s, dt_s);
  const auto& C = c.rotor_matrix_columns;
  for (int i = 0; i < 4; ++i) {
    out.rotor_forces_N[i] =
        ((C[0][i] * out.U[0] + C[1][i] * out.U[1]) + C[2][i] * out.U[2]) + C[3][i] * out.U[3];
  }
  return out;
}

/// The flight law's numbers of gains and a vehicle model: C_R from l and C, and each PID's
/// (its integral bound precomputed).
FlightControllerCoefficients<double> flight_controller_coefficients(
    const FlightControllerGains& gains, const FlightControllerModel& model);

}  // namespace quadforce
