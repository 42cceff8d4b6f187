// The environment: a horizontal ceiling that the vehicle's tool point can press.
#pragma once

#include <algorithm>
#include <cmath>

#include "quadforce/model/number.hpp"
#include "quadforce/model/math.hpp"

namespace quadforce {

/// A horizontal ceiling at height z_e modelled as a unilateral spring-damper.
struct CeilingParams {
  /// Height of the ceiling's lower surface above the world origin (m), z_e.
  double height_m = 5.0;
  /// Contact stiffness (N/m), k_e; 0 removes the ceiling's push (and the ceiling).
  double stiffness_N_per_m = 1000.0;
  /// Contact damping (N s/m) on the penetration rate.
  double damping_N_s_per_m = 0.0;
  /// Yaw friction at the contact: torque about the contact normal = coefficient (m) times the
  /// normal force (N), opposing the yaw rate. 0 disables it.
  double yaw_friction_coefficient_m = 0.0;
  /// Yaw rate (rad/s) over which the friction torque rises smoothly through zero:
  /// tau = -mu f_n tanh(omega_z / omega_s).
  double yaw_friction_rate_scale_rad_s = 0.1;
};

/// The contact at one instant.
struct ContactState {
  /// Tool-point penetration above the ceiling (m); negative when out of contact.
  double penetration_m = 0.0;
  /// Normal (compressive, >= 0) force of the ceiling on the tool (N), f_e in the paper.
  double normal_force_N = 0.0;
  /// Force on the vehicle in world frame (N): (0, 0, -normal_force).
  Vec3 force_W_N = Vec3::Zero();
  /// Torque on the vehicle about its centre of gravity, in body frame (N m).
  Vec3 torque_B_Nm = Vec3::Zero();
};

/// The ceiling's numbers per lane (T = double or Lanes4), as in CeilingParams.
template <class T>
struct CeilingCoefficients {
  T height_m;
  T stiffness_N_per_m;
  T damping_N_s_per_m;
  T yaw_friction_coefficient_m;
  T yaw_friction_rate_scale_rad_s;
};

inline CeilingCoefficients<double> coefficients_of(const CeilingParams& p) {
  return {p.height_m, p.stiffness_N_per_m, p.damping_N_s_per_m, p.yaw_friction_coefficient_m,
          p.yaw_friction_rate_scale_rad_s};
}

/// What the dynamics need of a contact: the normal force (N) and the torque about the centre of
/// gravity in body axes (N m).
template <class T>
struct ContactWrench {
  T normal_force_N;
  T torque_x_B_Nm, torque_y_B_Nm, torque_z_B_Nm;
};

/// Contact of a tool at the centre of gravity (the paper's case): the force passes through
/// the centre, so only the height z_W (m), the vertical speed vz_W (m/s) and, for yaw friction,
/// z_W expressed in the body frame (the last row of R_WB) and the body rates w_B (rad/s)
/// matter. Pushes, never pulls: f_n = max(0, k_e d + c_e d_dot) while the penetration d > 0.
/// Written once for one lane or several: lanes out of contact get exact zeros.
template <class T>
[[gnu::always_inline]] inline ContactWrench<T> ceiling_wrench_at_cg(
    const CeilingCoefficients<T>& c, const T& z_W_m, const T& vz_W_m_s, const T (&z_W_in_B)[3],
    const T& wx, const T& wy, const T& wz) {
  const T zero = broadcast<T>(0.0);
  ContactWrench<T> out{zero, zero, zero, zero};
  const T penetration_m = z_W_m - c.height_m;
  const auto touching = (penetration_m > zero) & (c.stiffness_N_per_m > zero);
  if (!any(touching)) return out;
  const T push = c.stiffness_N_per_m * penetration_m + c.damping_N_s_per_m * vz_W_m_s;
  out.normal_force_N = touching ? ((zero < push) ? push : zero) : zero;  // std::max(0, push)
  const auto rubbing = touching & (c.yaw_friction_coefficient_m > zero);
  if (!any(rubbing)) return out;
  const T yaw_rate_W = (z_W_in_B[0] * wx + z_W_in_B[1] * wy) + z_W_in_B[2] * wz;
  const T torque_z_W = -c.yaw_friction_coefficient_m * out.normal_force_N *
                       per_lane(T(yaw_rate_W / c.yaw_friction_rate_scale_rad_s),
                                [](double x) { return std::tanh(x); });
  out.torque_x_B_Nm = rubbing ? T(z_W_in_B[0] * torque_z_W) : zero;  // R^T (0, 0, tau)
  out.torque_y_B_Nm = rubbing ? T(z_W_in_B[1] * torque_z_W) : zero;
  out.torque_z_B_Nm = rubbing ? T(z_W_in_B[2] * torque_z_W) : zero;
  return out;
}

/// The same contact as a ContactState (penetration, force in world axes).
inline ContactState ceiling_contact_at_cg(const CeilingParams& ceiling, double z_W_m,
                                          double vz_W_m_s, const Vec3& z_W_in_B,
                                          const Vec3& w_B) {
  const double z_B[3] = {z_W_in_B.x(), z_W_in_B.y(), z_W_in_B.z()};
  const ContactWrench<double> w = ceiling_wrench_at_cg(coefficients_of(ceiling), z_W_m, vz_W_m_s,
                                                       z_B, w_B.x(), w_B.y(), w_B.z());
  ContactState c;
  c.penetration_m = z_W_m - ceiling.height_m;
  c.normal_force_N = w.normal_force_N;
  if (c.penetration_m > 0.0 && ceiling.stiffness_N_per_m > 0.0) {
    c.force_W_N = Vec3(0.0, 0.0, -w.normal_force_N);
  }
  c.torque_B_Nm = Vec3(w.torque_x_B_Nm, w.torque_y_B_Nm, w.torque_z_B_Nm);
  return c;
}

/// Contact of the tool point p_T = p_W + R_WB r_B against the ceiling, the same law at the
/// tool point, whose motion adds a torque and a rotational penetration rate. Inline: it runs in
/// every RK4 stage.
inline ContactState ceiling_contact(const CeilingParams& ceiling, const Vec3& tool_offset_B_m,
                                    const Vec3& p_W, const Vec3& v_W, const Mat3& R_WB,
                                    const Vec3& w_B) {
  if (tool_offset_B_m.isZero(0.0)) {
    return ceiling_contact_at_cg(ceiling, p_W.z(), v_W.z(), R_WB.row(2).transpose(), w_B);
  }
  ContactState c;
  // Only the tool point's height decides whether there is contact.
  c.penetration_m = p_W.z() + R_WB.row(2).dot(tool_offset_B_m) - ceiling.height_m;
  if (c.penetration_m <= 0.0 || ceiling.stiffness_N_per_m <= 0.0) return c;

  const Vec3 r_W = R_WB * tool_offset_B_m;
  const Vec3 w_W = R_WB * w_B;
  const double penetration_rate = v_W.z() + w_W.cross(r_W).z();
  c.normal_force_N = std::max(0.0, ceiling.stiffness_N_per_m * c.penetration_m +
                                       ceiling.damping_N_s_per_m * penetration_rate);
  c.force_W_N = Vec3(0.0, 0.0, -c.normal_force_N);

  Vec3 torque_W = r_W.cross(c.force_W_N);
  if (ceiling.yaw_friction_coefficient_m > 0.0) {
    torque_W.z() -= ceiling.yaw_friction_coefficient_m * c.normal_force_N *
                    std::tanh(w_W.z() / ceiling.yaw_friction_rate_scale_rad_s);
  }
  c.torque_B_Nm = R_WB.transpose() * torque_W;
  return c;
}

}  // namespace quadforce
