// 6-DOF Newton-Euler dynamics of the quadrotor with its rotor model, and the RK4 step.
#pragma once

#include <vector>

#include "quadforce/model/surface.hpp"
#include "quadforce/model/math.hpp"
#include "quadforce/model/plant_rates.hpp"
#include "quadforce/model/vehicle.hpp"

namespace quadforce {

/// Everything dynamic about the vehicle.
struct VehicleState {
  Vec3 p_W_m = Vec3::Zero();          ///< centre-of-gravity position in world (m)
  Vec3 v_W_m_s = Vec3::Zero();        ///< centre-of-gravity velocity in world (m/s)
  Quat q_WB = Quat::Identity();       ///< attitude, body to world (unit quaternion)
  Vec3 w_B_rad_s = Vec3::Zero();      ///< angular velocity of B in W, expressed in B (rad/s)
  Vec4 rotor_thrust_N = Vec4::Zero(); ///< produced rotor thrusts [F_F, F_B, F_R, F_L] (N)
};

/// Time derivative of VehicleState (the quaternion's as raw coefficients x, y, z, w).
struct VehicleStateDerivative {
  Vec3 p_dot = Vec3::Zero();
  Vec3 v_dot = Vec3::Zero();
  Vec4 q_dot = Vec4::Zero();
  Vec3 w_dot = Vec3::Zero();
  Vec4 thrust_dot = Vec4::Zero();
};

/// The fixed parts of the plant: vehicle, surface and gravity (never changed during a run).
struct PlantModel {
  VehicleParams vehicle;
  /// The surface the tool presses (the paper's ceiling by default): its normal force is f_e,
  /// the force the controller regulates and the force sensor measures.
  SurfaceParams surface;
  /// Further planes the vehicle can touch (a ground, walls; at most kMaxPlanes): their forces
  /// act on it, the sensor at the tool does not read them. None by default.
  std::vector<SurfaceParams> planes;
  /// Gravitational acceleration (m/s^2), acting along -z_W.
  double gravity_m_s2 = 9.81;
};

/// Precomputed quantities of a PlantModel used by every derivative evaluation.
class Plant {
 public:
  explicit Plant(const PlantModel& model);

  const PlantModel& model() const { return model_; }
  const RotorMixer& mixer() const { return mixer_; }

  /// Rotor thrust commands after the thrust limits (N).
  Vec4 saturate(const Vec4& thrust_command_N) const;

  /// Newton-Euler with the gyroscopic term w x (J w):
  ///   p_dot = v;  m v_dot = R_WB (0,0,sum F) + f_contact_W - m g z_W
  ///   q_dot = 1/2 q (x) (0, w_B);  J w_dot = tau_rotors + tau_contact - w x (J w)
  ///   F_dot = (F_cmd - F) / tau_motor (only with motor lag)
  /// Friction along the surface needs its anchor (rk4_step) and is not in it.
  VehicleStateDerivative derivative(const VehicleState& x, const Vec4& saturated_command_N) const;

  /// Contact with the surface at state x (contact_wrench). z_W_in_B: the last row of x's R_WB,
  /// which the caller has already formed.
  /// `anchors`: the friction anchors (plant_rates.hpp), or null for none.
  ContactState contact(const VehicleState& x, const Vec3& z_W_in_B,
                       const FrictionAnchors<double>* anchors = nullptr) const;

  /// One classical fourth-order Runge-Kutta step of length dt_s with the command held,
  /// followed by quaternion renormalisation; `anchor` the friction anchor held over it, or null.
  VehicleState rk4_step(const VehicleState& x, const Vec4& saturated_command_N, double dt_s,
                        const FrictionAnchors<double>* anchors = nullptr) const;

  /// The numbers the equations read (per lane: see CompiledLaw::simulate_lanes).
  const PlantCoefficients<double>& coefficients() const { return coefficients_; }
  bool has_lag() const { return has_lag_; }
  /// The tool offset is zero (the case lanes support).
  bool tool_at_cg() const { return tool_.at_cg; }
  /// The tool offset as contact_wrench takes it.
  const ToolOffset& tool() const { return tool_; }
  /// Bit i set where plane i touches the vehicle at its tool (environment_wrench).
  unsigned tool_planes() const { return tool_planes_; }
  /// The surface is a frictionless ceiling, normal (0, 0, -1), with the linear normal law, and
  /// there are no further planes: contact_wrench<true> applies alone (is_plain_ceiling).
  bool ceiling() const { return ceiling_; }

  /// The integrator's flat form of a state, and back (with lag, the thrusts are states; without,
  /// `held_thrust_N` becomes the state's rotor thrust).
  template <bool kLag>
  static FlatState<double, kLag> flatten(const VehicleState& x);
  template <bool kLag>
  static VehicleState unflatten(const FlatState<double, kLag>& s, const Vec4& held_thrust_N);

 private:
  /// contact_wrench of a tool away from the centre of gravity at flat state s (out of line).
  template <bool kCeiling, std::size_t n>
  ContactWrench<double> contact_at_tool(const std::array<double, n>& s,
                                        const double (&z_W_in_B)[3],
                                        const FrictionAnchors<double>* anchors) const;

  /// The contact for plant_rates: contact_wrench inline for the tool at the centre of gravity,
  /// else out of line; kCeiling: the law's branch for a ceiling, normal (0, 0, -1).
  template <bool kCeiling, std::size_t n>
  ContactWrench<double> contact_wrench(const std::array<double, n>& s,
                                       const double (&z_W_in_B)[3],
                                       const FrictionAnchors<double>* anchors) const;
  /// contact_wrench as the callable plant_rates takes (defined in the .cpp, its one user).
  template <bool kCeiling>
  auto contact_law(const FrictionAnchors<double>* anchors = nullptr) const;

  template <class Contact>
  VehicleStateDerivative derivative_of(const VehicleState& x, const Vec4& saturated_command_N,
                                       Contact contact) const;

  template <bool kLag>
  VehicleState rk4_step_of(const VehicleState& x, const Vec4& saturated_command_N, double dt_s,
                           const FrictionAnchors<double>* anchors) const;

  PlantModel model_;
  RotorMixer mixer_;
  PlantCoefficients<double> coefficients_;
  bool has_lag_;
  ToolOffset tool_;  ///< the tool offset as contact_wrench takes it
  unsigned tool_planes_;  ///< bit i: plane i touches at the tool
  bool ceiling_;     ///< is_plain_ceiling: the law's ceiling branch serves it alone
};

template <bool kLag>
inline FlatState<double, kLag> Plant::flatten(const VehicleState& x) {
  const Vec4& q = x.q_WB.coeffs();
  if constexpr (kLag) {
    const Vec4& F = x.rotor_thrust_N;
    return {x.p_W_m.x(), x.p_W_m.y(), x.p_W_m.z(), x.v_W_m_s.x(), x.v_W_m_s.y(), x.v_W_m_s.z(),
            q[0], q[1], q[2], q[3], x.w_B_rad_s.x(), x.w_B_rad_s.y(), x.w_B_rad_s.z(),
            F[0], F[1], F[2], F[3]};
  } else {
    return {x.p_W_m.x(), x.p_W_m.y(), x.p_W_m.z(), x.v_W_m_s.x(), x.v_W_m_s.y(), x.v_W_m_s.z(),
            q[0], q[1], q[2], q[3], x.w_B_rad_s.x(), x.w_B_rad_s.y(), x.w_B_rad_s.z()};
  }
}

template <bool kLag>
inline VehicleState Plant::unflatten(const FlatState<double, kLag>& s, const Vec4& held_thrust_N) {
  VehicleState x;
  x.p_W_m = Vec3(s[0], s[1], s[2]);
  x.v_W_m_s = Vec3(s[3], s[4], s[5]);
  x.q_WB.coeffs() = Vec4(s[6], s[7], s[8], s[9]);
  x.w_B_rad_s = Vec3(s[10], s[11], s[12]);
  if constexpr (kLag) {
    x.rotor_thrust_N = Vec4(s[13], s[14], s[15], s[16]);
  } else {
    x.rotor_thrust_N = held_thrust_N;
  }
  return x;
}

}  // namespace quadforce
