// The plant's equations of motion on a flat state, written once for a number type T: double for
// one episode (Plant), Lanes4 for four at a time (CompiledLaw::simulate_lanes). Both give
// the same bits per lane: the same IEEE operations in the same order, no contraction into FMA,
// library functions (tanh) called lane by lane.
#pragma once

#include <array>
#include <cmath>

#include "quadforce/model/surface.hpp"
#include "quadforce/model/number.hpp"

namespace quadforce {

/// The numbers of a PlantModel the dynamics read, per lane. SI units as in PlantModel.
template <class T>
struct PlantCoefficients {
  T inverse_mass_per_kg;
  T gravity_m_s2;
  T inertia_x_kg_m2, inertia_y_kg_m2, inertia_z_kg_m2;  ///< diagonal of J (body axes)
  T inverse_inertia_x, inverse_inertia_y, inverse_inertia_z;  ///< 1 / J (1 / (kg m^2))
  SurfaceCoefficients<T> surface;  ///< the surface: its normal force is f_e
  /// The further planes (PlantModel::planes); absent ones have stiffness 0 (no contact).
  SurfaceCoefficients<T> planes[kMaxPlanes];
  T rotor_time_constant_s;  ///< used with motor lag only
  T thrust_min_N, thrust_max_N;  ///< bounds on each rotor's thrust (N)
  /// The rotor allocation A (RotorMixer::allocation_matrix) by columns: U = A F, column j
  /// that of rotor j (F_F, F_B, F_R, F_L), rows u_T, u_phi, u_theta, u_psi.
  T rotor_allocation_columns[4][4];
};

/// A rotor thrust command after the thrust limits (N): Eigen's cwiseMax(min).cwiseMin(max),
/// that is std::max then std::min, for one lane or several.
template <class T>
[[gnu::always_inline]] inline T saturated_thrust(const PlantCoefficients<T>& c,
                                                 const T& command_N) {
  const T at_least_min = select(command_N < c.thrust_min_N, c.thrust_min_N, command_N);
  return select(c.thrust_max_N < at_least_min, c.thrust_max_N, at_least_min);
}

/// U = [u_T (N), tau_B (N m)] = A F of rotor thrusts F (N), the products and sums in the order
/// of Eigen's A * F (column by column), for one lane or several.
template <class T>
[[gnu::always_inline]] inline void rotor_wrench(const PlantCoefficients<T>& c, const T (&F)[4],
                                                T (&U)[4]) {
  const auto& a = c.rotor_allocation_columns;
  for (int i = 0; i < 4; ++i) {
    U[i] = ((a[0][i] * F[0] + a[1][i] * F[1]) + a[2][i] * F[2]) + a[3][i] * F[3];
  }
}

/// The integrator's state: p_W (0-2, m), v_W (3-5, m/s), q_WB as x, y, z, w (6-9), w_B (10-12,
/// rad/s) and, with motor lag only, the rotor thrusts (13-16, N).
template <class T, bool kLag>
using FlatState = std::array<T, kLag ? 17 : 13>;

/// contact_wrench (surface.hpp) at a flat state s, z_W_in_B being the last row of the rotation
/// of its q / |q|; `anchor` the friction anchor, or null.
template <bool kCeiling, class T, std::size_t n>
[[gnu::always_inline]] inline ContactWrench<T> contact_wrench_at(
    const SurfaceCoefficients<T>& c, const ToolOffset& tool, const std::array<T, n>& s,
    const T (&z_W_in_B)[3], const FrictionAnchor<T>* anchor = nullptr) {
  const T p_W[3] = {s[0], s[1], s[2]};
  const T v_W[3] = {s[3], s[4], s[5]};
  const T q_WB[4] = {s[6], s[7], s[8], s[9]};
  const T w_B[3] = {s[10], s[11], s[12]};
  return contact_wrench<kCeiling>(c, tool, p_W, v_W, q_WB, z_W_in_B, w_B, anchor);
}

/// The friction anchors of the surface ([0]) and of each further plane ([1 + i]).
template <class T>
struct FrictionAnchors {
  FrictionAnchor<T> of[1 + kMaxPlanes];
};

/// Whether plane i of c is present in some lane (stiffness > 0).
template <class T>
[[gnu::always_inline]] inline bool plane_present(const PlantCoefficients<T>& c, std::size_t i) {
  return any(c.planes[i].stiffness_N_per_m > broadcast<T>(0.0));
}

/// Every lane's surface a frictionless ceiling of the linear law (is_linear_ceiling) and no
/// further plane: the environment the ceiling branch of the contact law serves alone.
template <class T>
[[gnu::always_inline]] inline bool is_plain_ceiling(const PlantCoefficients<T>& c) {
  if (!is_linear_ceiling(c.surface)) return false;
  for (std::size_t i = 0; i < kMaxPlanes; ++i) {
    if (plane_present(c, i)) return false;
  }
  return true;
}

/// The environment's wrench at a flat state s: the surface's contact at the tool
/// (contact_wrench_at, its f_e and force), and the further planes' forces and torques added
/// (planes_force_W_N, torque_B_Nm), each plane touched at the tool or at the centre of gravity
/// (SurfaceParams::touches_tool, held in tool_planes: bit i for plane i). kCeiling: is_plain_ceiling
/// (no planes). `anchors`: the friction anchors, or null.
template <bool kCeiling, class T, std::size_t n>
[[gnu::always_inline]] inline ContactWrench<T> environment_wrench(
    const PlantCoefficients<T>& c, const ToolOffset& tool, unsigned tool_planes,
    const std::array<T, n>& s, const T (&z_W_in_B)[3], const FrictionAnchors<T>* anchors) {
  ContactWrench<T> w = contact_wrench_at<kCeiling>(
      c.surface, tool, s, z_W_in_B, kCeiling || anchors == nullptr ? nullptr : &anchors->of[0]);
  if constexpr (!kCeiling) {
    for (std::size_t i = 0; i < kMaxPlanes; ++i) {
      if (!plane_present(c, i)) continue;
      const bool at_tool = ((tool_planes >> i) & 1u) != 0;
      const ContactWrench<T> p = contact_wrench_at<false>(
          c.planes[i], at_tool ? tool : ToolOffset{}, s, z_W_in_B,
          anchors == nullptr ? nullptr : &anchors->of[1 + i]);
      w.planes_normal_force_N[i] = p.normal_force_N;
      w.planes_penetration_m[i] = p.penetration_m;
      for (int k = 0; k < 3; ++k) {
        w.planes_force_tangential_W_N[i][k] = p.force_tangential_W_N[k];
        w.planes_force_W_N[k] =
            w.planes_force_W_N[k] + (p.force_normal_W_N[k] + p.force_tangential_W_N[k]);
        w.torque_B_Nm[k] = w.torque_B_Nm[k] + p.torque_B_Nm[k];
      }
    }
  }
  return w;
}

/// update_friction_anchor (surface.hpp) at a flat state s.
template <class T, std::size_t n>
[[gnu::always_inline]] inline void update_friction_anchor_at(const SurfaceCoefficients<T>& c,
                                                             const ToolOffset& tool,
                                                             const std::array<T, n>& s,
                                                             const T (&z_W_in_B)[3],
                                                             FrictionAnchor<T>& anchor) {
  const T p_W[3] = {s[0], s[1], s[2]};
  const T v_W[3] = {s[3], s[4], s[5]};
  const T q_WB[4] = {s[6], s[7], s[8], s[9]};
  const T w_B[3] = {s[10], s[11], s[12]};
  update_friction_anchor(c, tool, p_W, v_W, q_WB, z_W_in_B, w_B, anchor);
}

/// Every friction anchor moved to the flat state s (update_friction_anchor_at): the surface's
/// and each present plane's. The general branch's.
template <class T, std::size_t n>
[[gnu::always_inline]] inline void update_friction_anchors_at(const PlantCoefficients<T>& c,
                                                              const ToolOffset& tool,
                                                              unsigned tool_planes,
                                                              const std::array<T, n>& s,
                                                              const T (&z_W_in_B)[3],
                                                              FrictionAnchors<T>& anchors) {
  update_friction_anchor_at(c.surface, tool, s, z_W_in_B, anchors.of[0]);
  for (std::size_t i = 0; i < kMaxPlanes; ++i) {
    if (!plane_present(c, i)) continue;
    const bool at_tool = ((tool_planes >> i) & 1u) != 0;
    update_friction_anchor_at(c.planes[i], at_tool ? tool : ToolOffset{}, s, z_W_in_B,
                              anchors.of[1 + i]);
  }
}

/// The derivative of a flat state: Newton-Euler with the gyroscopic term, quaternion
/// kinematics, and with lag the first-order motors. U = [u_T (N), tau_B (N m)] is the rotor
/// wrench, formed by the caller (from the thrust states with lag), F the saturated rotor
/// command (N, lag only). `contact(s, z_W_in_B)` gives the ContactWrench<T> at s (contact_wrench
/// of surface.hpp), z_W_in_B being the last row of the rotation of q / |q|.
template <class T, bool kLag, class Contact>
[[gnu::always_inline]] inline FlatState<T, kLag> plant_rates(const PlantCoefficients<T>& c,
                                                             const FlatState<T, kLag>& s,
                                                             const T (&U)[4], const T (&F)[4],
                                                             Contact contact) {
  const T& qx = s[6];
  const T& qy = s[7];
  const T& qz = s[8];
  const T& qw = s[9];
  const T& wx = s[10];
  const T& wy = s[11];
  const T& wz = s[12];

  // The third column (z_B in W) and third row (z_W in B) of the rotation of q / |q|, the same
  // products as rotation_of: RK4 stages carry slightly non-unit q.
  const T two_over_n2 = 2.0 / (qx * qx + qy * qy + qz * qz + qw * qw);
  const T r22 = 1.0 - two_over_n2 * (qx * qx + qy * qy);
  const T r02 = two_over_n2 * (qx * qz + qw * qy);
  const T r12 = two_over_n2 * (qy * qz - qw * qx);
  const T z_W_in_B[3] = {two_over_n2 * (qx * qz - qw * qy), two_over_n2 * (qy * qz + qw * qx),
                         r22};
  const ContactWrench<T> f = contact(s, z_W_in_B);

  FlatState<T, kLag> d;
  d[0] = s[3];
  d[1] = s[4];
  d[2] = s[5];
  // m v_dot = R_WB (0, 0, u_T) + f_contact_W - m g z_W, the contact's normal and tangential
  // parts. Their zero components are -0, which adds exactly: a ceiling's push leaves the
  // horizontal accelerations' bits, and its vertical one is r22 u_T - f_n.
  const T(&f_n)[3] = f.force_normal_W_N;
  const T(&f_t)[3] = f.force_tangential_W_N;
  const T(&f_p)[3] = f.planes_force_W_N;
  d[3] = (((r02 * U[0] + f_n[0]) + f_t[0]) + f_p[0]) * c.inverse_mass_per_kg;
  d[4] = (((r12 * U[0] + f_n[1]) + f_t[1]) + f_p[1]) * c.inverse_mass_per_kg;
  d[5] = (((r22 * U[0] + f_n[2]) + f_t[2]) + f_p[2]) * c.inverse_mass_per_kg - c.gravity_m_s2;

  // q_dot = 1/2 q (x) (0, w), Hamilton product, on the (x, y, z, w) coefficient order.
  d[6] = 0.5 * (qw * wx + qy * wz - qz * wy);
  d[7] = 0.5 * (qw * wy + qz * wx - qx * wz);
  d[8] = 0.5 * (qw * wz + qx * wy - qy * wx);
  d[9] = -0.5 * (qx * wx + qy * wy + qz * wz);

  // J w_dot = tau - w x (J w), J diagonal.
  const T hx = c.inertia_x_kg_m2 * wx;
  const T hy = c.inertia_y_kg_m2 * wy;
  const T hz = c.inertia_z_kg_m2 * wz;
  d[10] = c.inverse_inertia_x * (U[1] + f.torque_B_Nm[0] - (wy * hz - wz * hy));
  d[11] = c.inverse_inertia_y * (U[2] + f.torque_B_Nm[1] - (wz * hx - wx * hz));
  d[12] = c.inverse_inertia_z * (U[3] + f.torque_B_Nm[2] - (wx * hy - wy * hx));

  if constexpr (kLag) {
    for (std::size_t i = 0; i < 4; ++i) d[13 + i] = (F[i] - s[13 + i]) / c.rotor_time_constant_s;
  }
  return d;
}

/// x + h k, element by element.
template <class T, std::size_t n>
[[gnu::always_inline]] inline std::array<T, n> advanced(const std::array<T, n>& x, double h,
                                                        const std::array<T, n>& k) {
  std::array<T, n> y;
  for (std::size_t i = 0; i < n; ++i) y[i] = x[i] + h * k[i];
  return y;
}

/// How far |q|^2 may be from 1 for rk4_rates_step's first-order renormalisation.
inline constexpr double kNearUnitNorm2 = 1e-8;

/// One classical RK4 step of length dt_s with the rotor command F (N) held. Without lag every
/// stage takes the rotor wrench held_U = rotor_wrench(F), formed once by the caller; with lag
/// each stage forms its own from its thrust states (held_U is not read). `contact` as for
/// plant_rates. The quaternion is then renormalised: |q|^2 = (x^2 + z^2) + (y^2 + w^2), and q is
/// scaled by (3 - |q|^2) / 2 when |q|^2 is within kNearUnitNorm2 of 1 (always, in practice),
/// else divided by |q| (left as it is if |q| = 0).
template <class T, bool kLag, class Contact>
[[gnu::always_inline]] inline FlatState<T, kLag> rk4_rates_step(const PlantCoefficients<T>& c,
                                                                const FlatState<T, kLag>& x,
                                                                const T (&F)[4],
                                                                const T (&held_U)[4],
                                                                double dt_s, Contact contact) {
  T U[4];
  const auto wrench = [&](const FlatState<T, kLag>& s) {
    if constexpr (kLag) {
      const T thrust[4] = {s[13], s[14], s[15], s[16]};
      rotor_wrench(c, thrust, U);
    } else {
      (void)s;
      for (int j = 0; j < 4; ++j) U[j] = held_U[j];
    }
  };
  wrench(x);
  const FlatState<T, kLag> k1 = plant_rates<T, kLag>(c, x, U, F, contact);
  const FlatState<T, kLag> x2 = advanced(x, 0.5 * dt_s, k1);
  if constexpr (kLag) wrench(x2);
  const FlatState<T, kLag> k2 = plant_rates<T, kLag>(c, x2, U, F, contact);
  const FlatState<T, kLag> x3 = advanced(x, 0.5 * dt_s, k2);
  if constexpr (kLag) wrench(x3);
  const FlatState<T, kLag> k3 = plant_rates<T, kLag>(c, x3, U, F, contact);
  const FlatState<T, kLag> x4 = advanced(x, dt_s, k3);
  if constexpr (kLag) wrench(x4);
  const FlatState<T, kLag> k4 = plant_rates<T, kLag>(c, x4, U, F, contact);

  FlatState<T, kLag> y;
  const double h6 = dt_s / 6.0;
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = x[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);

  // Renormalise q. An RK4 step leaves |q|^2 = 1 + e with e tiny; then the first-order factor
  // (3 - |q|^2) / 2 equals 1 / |q| up to 3 e^2 / 8 <= 4e-17 for |e| <= 1e-8, under half an ulp,
  // and it keeps a square root and a division (about 25 cycles) off the chain from one step
  // to the next. Further from unit length, divide by the root.
  const T n2 = (y[6] * y[6] + y[8] * y[8]) + (y[7] * y[7] + y[9] * y[9]);
  const T deviation = n2 - 1.0;
  const auto near_unit = (deviation <= kNearUnitNorm2) & (deviation >= -kNearUnitNorm2);
  const T factor = (3.0 - n2) * 0.5;
  if (all(near_unit)) {
    for (std::size_t i = 6; i < 10; ++i) y[i] = y[i] * factor;
  } else {
    const auto positive = n2 > broadcast<T>(0.0);
    const T norm = per_lane(n2, [](double v) { return std::sqrt(v); });
    for (std::size_t i = 6; i < 10; ++i) {
      y[i] = near_unit ? T(y[i] * factor) : (positive ? T(y[i] / norm) : y[i]);
    }
  }
  return y;
}

}  // namespace quadforce
