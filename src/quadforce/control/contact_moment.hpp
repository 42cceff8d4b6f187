// The contact moment's compensation (not in the paper; docs/controllers.md#contact-moment): a
// tool away from the centre of gravity turns the pressing force into a torque, r_B x F_B,
// which the paper's attitude PIDs meet only through an attitude error. On a surface that grips
// the friction then carries it: for the tool r_B = (r_x, 0, r_z) pressing a ceiling with f,
// holding the torque without the controller takes a tangential force r_x f / r_z, so a tool 5
// cm ahead and 10 cm above needs mu >= 0.5 to stick; at the impact it is a pivot, and the
// vehicle can flip about it. Compensated, the controller adds the opposite of the torque that
// the measured normal force makes at the tool, so that neither the attitude nor the friction
// has to carry it:
//   tau_ff_B = -(r_B x (f_measured R_WB^T n_W))
// with r_B and n_W the controller's model of the tool and the surface (the scenario's, as it
// knows m and l), R_WB from the measured attitude. Only the normal force: its tangential part
// is the friction, whose torque the compensation would feed back on itself. Off by default.
#pragma once

#include "quadforce/model/number.hpp"
#include "quadforce/model/surface.hpp"

namespace quadforce {

/// Whether the controller adds the contact moment's opposite to its torques.
enum class ContactMoment {
  kIgnored,      ///< the paper: the attitude PIDs meet it through their error
  kCompensated,  ///< tau_ff_B = -(r_B x f R^T n), from the measured normal force
};

/// What the compensation knows of the task (SI units): the tool point r_B (m, body frame, from
/// the centre of gravity) and the surface's unit normal n_W (world frame, out of the surface).
template <class T>
struct ContactMomentCoefficients {
  T tool_B_m[3];
  T normal_W[3];
};

/// tau_ff_B (N m, body frame) for the measured normal force f_N (N, compressive >= 0) at the
/// measured attitude q_WB (x, y, z, w).
template <class T>
[[gnu::always_inline]] inline void contact_moment_feedforward(const ContactMomentCoefficients<T>& c,
                                                              const T (&q_WB)[4], const T& f_N,
                                                              T (&tau_B_Nm)[3]) {
  // R^T n: the rows of R_WB are the world axes in body coordinates.
  T R0[3], R1[3], R2[3];
  rotation_rows(q_WB, R0, R1, R2);
  const T(&n)[3] = c.normal_W;
  const T(&r)[3] = c.tool_B_m;
  T F[3];
  for (int i = 0; i < 3; ++i) F[i] = f_N * ((n[0] * R0[i] + n[1] * R1[i]) + n[2] * R2[i]);
  tau_B_Nm[0] = -(r[1] * F[2] - r[2] * F[1]);
  tau_B_Nm[1] = -(r[2] * F[0] - r[0] * F[2]);
  tau_B_Nm[2] = -(r[0] * F[1] - r[1] * F[0]);
}

}  // namespace quadforce
