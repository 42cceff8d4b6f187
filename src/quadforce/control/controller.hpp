// The interface every controller implements: what it is given at a control update (the
// measured state, the measured contact wrench and the references) and what it returns (rotor
// thrust commands). The paper's controller (paper_controller.hpp) is one implementation; a
// user's controller is another, registered under a `controller.kind` (kinds/controller_registry.hpp).
//
// Frames and units (docs/conventions.md): world W with z up; body B at the centre of gravity,
// x forward (toward the Front rotor), y left, z up; SI units. Plain doubles and arrays only, so
// that the structs have one layout in every build of a program (no Eigen fixed-size members).
#pragma once

#include <limits>

namespace quadforce {

/// What a controller is given at one control update. The measured values come from the
/// sensor stage (sim/sensors.hpp); with ideal sensors they are the true state.
struct ControllerInput {
  double t_s = 0.0;  ///< time of the update (s)

  // Measured state.
  double p_W_m[3] = {};        ///< centre-of-gravity position in W (m)
  double v_W_m_s[3] = {};      ///< centre-of-gravity velocity in W (m/s)
  double q_WB[4] = {0.0, 0.0, 0.0, 1.0};  ///< attitude B -> W as a unit quaternion (x, y, z, w)
  double w_B_rad_s[3] = {};    ///< angular velocity of B in W, expressed in B (rad/s)
  /// Z-Y-X Euler angles of q_WB (rad): roll, pitch, and yaw unwrapped (continuous over turns).
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
  /// Euler-angle rates (rad/s) of w_B.
  double roll_rate_rad_s = 0.0, pitch_rate_rad_s = 0.0, yaw_rate_rad_s = 0.0;
  /// R_WB(2,2) = cos(roll) cos(pitch): the cosine of the tilt.
  double cos_roll_cos_pitch = 1.0;

  // Measured contact (a force/torque sensor at the tool).
  double f_contact_N = 0.0;        ///< normal contact force, compressive positive (N): f_e
  double force_W_N[3] = {};        ///< contact force on the vehicle, in W (N)
  double torque_B_Nm[3] = {};      ///< contact torque about the centre of gravity, in B (N m)

  // References at t_s (the scenario's schedules).
  double z_ref_m = 0.0;            ///< altitude reference z_d (m)
  double roll_ref_rad = 0.0, pitch_ref_rad = 0.0, yaw_ref_rad = 0.0;  ///< attitude refs (rad)
  double f_desired_N = 0.0;        ///< desired contact force f_d (N, compressive positive)
  double x_ref_m = 0.0, y_ref_m = 0.0;  ///< horizontal position references in W (m)
};

/// What a controller returns. rotor_thrust_N is the command; the rest are signals that the
/// trajectory logs. Before each update the simulator sets them to what a controller without
/// them shows (z_c = 0, z_cmd = z_ref, not engaged, U unknown); when U is left unknown (NaN) the
/// trajectory shows the wrench the rotor commands produce.
struct ControllerOutput {
  /// Rotor thrust commands [F_F, F_B, F_R, F_L] (N), before the rotors' thrust limits.
  double rotor_thrust_N[4] = {};
  /// The wrench demanded: [u_T (N), u_phi, u_theta, u_psi (N m) about body x, y, z].
  double U[4] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
                 std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  double z_c_m = 0.0;     ///< a force loop's correction of the altitude reference (m)
  double z_cmd_m = 0.0;   ///< the altitude reference the altitude loop tracks (m)
  bool force_control_engaged = false;
};

/// A controller: a small class with explicit dt, no I/O, and no allocation and no exception in
/// update (it is noexcept). reset() returns it to the state it was constructed in.
class Controller {
 public:
  virtual ~Controller() = default;
  virtual void reset() noexcept = 0;
  /// One control update of period dt_s (> 0); sets out.rotor_thrust_N (and the signals it has).
  virtual void update(const ControllerInput& in, double dt_s, ControllerOutput& out) noexcept = 0;
};

}  // namespace quadforce
