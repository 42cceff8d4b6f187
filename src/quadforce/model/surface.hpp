// The environment: a plane surface that the vehicle's tool point can press (the paper's ceiling
// by default; a wall or an inclined plane is another point and normal), and its one contact law.
#pragma once

#include <array>
#include <cmath>

#include "quadforce/model/math.hpp"
#include "quadforce/model/number.hpp"

namespace quadforce {

/// How the surface's normal force grows with the tool's depth d (m) and its rate d_dot (m/s).
enum class NormalLaw {
  /// f = k d + c d_dot: the paper's spring (eq. 11), with a linear damper.
  kLinear,
  /// f = k d^n (1 + 3/2 alpha d_dot): Hunt and Crossley (1975), "Coefficient of restitution
  /// interpreted as damping in vibroimpact", J. Appl. Mech. 42(2); in the form of Marhefka and
  /// Orin (1999), IEEE Trans. SMC-A 29(6). The damping grows with the depth, so the force
  /// starts and ends at zero, without the linear damper's jump at touch-down.
  kHuntCrossley,
};

/// Coulomb friction at the tool point with stiction (off while mu_static = 0): the tool is held
/// to an anchor on the surface by a tangential spring-damper, F_t = -(k_t e + c_t v_t), e the
/// tangential displacement from the anchor and v_t the tangential velocity. The tool sticks
/// (the anchor stays, the tool does not creep) until the spring's k_t |e| passes
/// mu_static f_n; it then slides with |F_t| = mu_kinetic f_n against the motion, the anchor
/// dragged behind at k_t |e| = mu_kinetic f_n, until k_t |e| falls within mu_kinetic f_n (the
/// tool has stopped or turned back), where it sticks again. The
/// elasto-plastic reading of Coulomb's law with a presliding spring (Dahl 1968; Dupont,
/// Hayward, Armstrong and Altpeter, "Single state elastoplastic friction models", IEEE Trans.
/// Automatic Control 47(5), 2002), with the anchor moved once per physics step
/// (update_friction_anchor) and held within it.
struct FrictionParams {
  double mu_static = 0.0;   ///< breakaway coefficient; 0 turns friction off
  double mu_kinetic = 0.0;  ///< sliding coefficient, <= mu_static
  /// k_t (N/m): the presliding stiffness (a held tool gives F / k_t before it breaks away).
  double stiffness_N_per_m = 10000.0;
  /// c_t (N s/m): the presliding damping; 200 damps k_t = 10000 N/m critically for 1 kg.
  double damping_N_s_per_m = 200.0;
};

/// A plane surface modelled as a unilateral spring-damper on the tool point. The default is the
/// paper's ceiling: normal (0, 0, -1) through (0, 0, z_e), z_e = 5 m.
struct SurfaceParams {
  /// A point of the plane (m, world frame). Scenario files give the plane's distance from the
  /// origin instead (environment.surface.distance): point = -distance * normal.
  Vec3 point_W_m = Vec3(0.0, 0.0, 5.0);
  /// Unit normal of the plane (world frame), pointing out of the surface into the free side,
  /// where the vehicle flies; the contact force on the vehicle is along it.
  Vec3 normal_W = Vec3(0.0, 0.0, -1.0);
  /// Contact stiffness (N/m), k_e; 0 removes the surface's push (and the surface).
  double stiffness_N_per_m = 1000.0;
  /// Contact damping (N s/m) on the penetration rate (kLinear).
  double damping_N_s_per_m = 0.0;
  NormalLaw normal_law = NormalLaw::kLinear;
  /// kHuntCrossley: the depth's exponent n (1.5 for Hertz's sphere on a plane); stiffness_N_per_m
  /// is then k in N/m^n.
  double hunt_crossley_exponent = 1.5;
  /// kHuntCrossley: alpha (s/m), the damping per unit of the penetration rate; for low impact
  /// speeds the coefficient of restitution is about 1 - alpha v_impact.
  double hunt_crossley_damping_s_per_m = 0.0;
  /// Spin friction at the contact: torque about the surface normal (the yaw axis for a ceiling)
  /// = coefficient (m) times the normal force (N), opposing the spin rate. 0 disables it.
  double yaw_friction_coefficient_m = 0.0;
  /// Spin rate (rad/s) over which the friction torque rises smoothly through zero:
  /// tau = -mu f_n tanh(omega_n / omega_s), omega_n the angular rate about the normal.
  double yaw_friction_rate_scale_rad_s = 0.1;
  /// Friction along the surface at the tool point (off by default).
  FrictionParams friction;
  /// Of a further plane (PlantModel::planes): whether it touches the vehicle at its centre of
  /// gravity (a ground under a vehicle without landing gear) or at the tool. The surface itself
  /// is always touched at the tool.
  bool touches_tool = false;

  /// The signed distance (m) from the world origin to the plane along -normal: -normal . point
  /// (for the default ceiling its height z_e).
  double distance_m() const { return -normal_W.dot(point_W_m); }
};

/// How many further planes (PlantModel::planes: a ground, walls) a scenario may have beside its
/// surface.
inline constexpr std::size_t kMaxPlanes = 3;

/// The surface's numbers per lane (T = double or Lanes4), in the form the law reads them.
template <class T>
struct SurfaceCoefficients {
  /// g = -normal_W: the unit vector into the surface (world frame). Its zero components are +0
  /// (see contact_wrench: the force is formed as -(f_n g) so that those components are -0).
  T into_surface_W[3];
  /// The plane's distance from the origin along g (m): g . point = SurfaceParams::distance_m().
  T distance_m;
  T stiffness_N_per_m;
  T damping_N_s_per_m;
  T yaw_friction_coefficient_m;
  T yaw_friction_rate_scale_rad_s;
  /// Hunt-Crossley's exponent n, or 0 for the linear law.
  T hunt_crossley_exponent;
  /// Hunt-Crossley's rate gain 3/2 alpha (s/m).
  T hunt_crossley_rate_gain_s_per_m;
  /// Friction (FrictionParams): mu_static (0: none), mu_kinetic, k_t (N/m), c_t (N s/m).
  T friction_mu_static, friction_mu_kinetic, friction_stiffness_N_per_m, friction_damping_N_s_per_m;
};

inline SurfaceCoefficients<double> coefficients_of(const SurfaceParams& p) {
  // 0 - n rather than -n: a zero component of the normal becomes +0 whatever its sign.
  const Vec3 g(0.0 - p.normal_W.x(), 0.0 - p.normal_W.y(), 0.0 - p.normal_W.z());
  return {{g.x(), g.y(), g.z()},
          g.dot(p.point_W_m),
          p.stiffness_N_per_m,
          p.damping_N_s_per_m,
          p.yaw_friction_coefficient_m,
          p.yaw_friction_rate_scale_rad_s,
          p.normal_law == NormalLaw::kHuntCrossley ? p.hunt_crossley_exponent : 0.0,
          1.5 * p.hunt_crossley_damping_s_per_m,
          p.friction.mu_static,
          p.friction.mu_kinetic,
          p.friction.stiffness_N_per_m,
          p.friction.damping_N_s_per_m};
}

/// Where the tool (the contact point) sits on the vehicle: r_B (m, body frame, from the centre of
/// gravity), and whether it is the centre itself (the paper's case, and the one the lanes run).
struct ToolOffset {
  double r_B_m[3] = {0.0, 0.0, 0.0};
  bool at_cg = true;
};

inline ToolOffset tool_offset_of(const Vec3& r_B_m) {
  return {{r_B_m.x(), r_B_m.y(), r_B_m.z()}, r_B_m.isZero(0.0)};
}

/// The contact at one instant, for one lane or several.
template <class T>
struct ContactWrench {
  /// Depth of the tool point beyond the plane, along -normal (m); negative when apart.
  T penetration_m;
  /// Normal (compressive, >= 0) force of the surface on the tool (N), f_e in the paper.
  T normal_force_N;
  /// The force on the vehicle in world frame (N), normal part f_n * normal_W and tangential
  /// part (friction along the surface, FrictionParams; -0 without it). Components that are
  /// zero are -0, the number that adds without changing any other (x + -0 = x for every x,
  /// x + +0 is +0 for x = -0), so that a force that is zero leaves the rotor acceleration's bits.
  T force_normal_W_N[3];
  T force_tangential_W_N[3];
  /// The torque on the vehicle about its centre of gravity, in body frame (N m): the force's
  /// lever (tool away from the centre) and the spin friction; with the further planes
  /// (environment_wrench), theirs too.
  T torque_B_Nm[3];
  /// The further planes' force on the vehicle (environment_wrench; N, world frame): -0 without
  /// them, as a force that is zero.
  T planes_force_W_N[3];
  /// Each further plane's normal force (N, >= 0) and the penetration of the point it touches
  /// (m, negative when apart), in the order of PlantModel::planes (environment_wrench); 0 for
  /// the planes a scenario does not have.
  T planes_normal_force_N[kMaxPlanes];
  T planes_penetration_m[kMaxPlanes];
  /// Each further plane's tangential force (friction; N, world frame), -0 without it: with
  /// planes_normal_force_N and the plane's normal, each plane's force in parts.
  T planes_force_tangential_W_N[kMaxPlanes][3];
};

/// The contact at one instant (one episode), as the trajectory records it.
struct ContactState {
  /// Tool-point penetration beyond the plane (m); negative when out of contact.
  double penetration_m = 0.0;
  /// Normal (compressive, >= 0) force of the surface on the tool (N), f_e in the paper.
  double normal_force_N = 0.0;
  /// Force on the vehicle in world frame (N): normal + tangential part.
  Vec3 force_W_N = Vec3::Zero();
  /// Its tangential part (N, world frame): friction along the surface.
  Vec3 force_tangential_W_N = Vec3::Zero();
  /// Torque on the vehicle about its centre of gravity, in body frame (N m), the further
  /// planes' included.
  Vec3 torque_B_Nm = Vec3::Zero();
  /// The further planes' force on the vehicle (N, world frame).
  Vec3 planes_force_W_N = Vec3::Zero();
  /// Each further plane's normal force (N) and penetration (m), as in ContactWrench.
  std::array<double, kMaxPlanes> planes_normal_force_N{};
  std::array<double, kMaxPlanes> planes_penetration_m{};
  /// Each further plane's tangential force (N, world frame), as in ContactWrench.
  std::array<Vec3, kMaxPlanes> planes_force_tangential_W_N{Vec3::Zero(), Vec3::Zero(),
                                                           Vec3::Zero()};
};

/// Rows 0 and 1 of the rotation of q / |q| (coefficients x, y, z, w; any non-zero q): the
/// products of rotation_of, scaled by 2 / |q|^2 summed as plant_rates sums it for row 2, which
/// the caller has formed already.
template <class T>
[[gnu::always_inline]] inline void rotation_rows_01(const T (&q)[4], T (&row0)[3], T (&row1)[3]) {
  const T& x = q[0];
  const T& y = q[1];
  const T& z = q[2];
  const T& w = q[3];
  const T s = 2.0 / (x * x + y * y + z * z + w * w);
  row0[0] = 1.0 - s * (y * y + z * z);
  row0[1] = s * (x * y - w * z);
  row0[2] = s * (x * z + w * y);
  row1[0] = s * (x * y + w * z);
  row1[1] = 1.0 - s * (x * x + z * z);
  row1[2] = s * (y * z - w * x);
}

/// The three rows of the rotation of q / |q| (rows 0 and 1 as rotation_rows_01; row 2, z_W in
/// body axes, with the same scale).
template <class T>
[[gnu::always_inline]] inline void rotation_rows(const T (&q)[4], T (&row0)[3], T (&row1)[3],
                                                 T (&row2)[3]) {
  rotation_rows_01(q, row0, row1);
  const T s = 2.0 / (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  row2[0] = s * (q[0] * q[2] - q[3] * q[1]);
  row2[1] = s * (q[1] * q[2] + q[3] * q[0]);
  row2[2] = 1.0 - s * (q[0] * q[0] + q[1] * q[1]);
}

template <class T>
[[gnu::always_inline]] inline T dot3(const T (&a)[3], const T (&b)[3]) {
  return (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2];
}

/// Whether every lane's surface is a ceiling, normal (0, 0, -1), with the linear normal law and
/// no friction along it (the paper's): contact_wrench<true> may then be used. (g, the vector
/// into the surface, is then exactly (+0, +0, 1).) Any other law takes the general branch, so
/// that the paper's path pays nothing for it.
template <class T>
[[gnu::always_inline]] inline bool is_linear_ceiling(const SurfaceCoefficients<T>& c) {
  const T zero = broadcast<T>(0.0);
  return all((c.into_surface_W[0] == zero) & (c.into_surface_W[1] == zero) &
             (c.into_surface_W[2] == broadcast<T>(1.0)) & (c.hunt_crossley_exponent == zero) &
             (c.friction_mu_static == zero));
}

/// Where the tool point is and how it moves, for a tool away from the centre of gravity: the
/// rotation's first two rows (row 2 is z_W_in_B), r_W = R r_B and w_W = R w_B (world frame).
template <class T>
struct ToolMotion {
  T R0[3], R1[3];
  T r_W[3], w_W[3];
};

template <class T>
[[gnu::always_inline]] inline ToolMotion<T> tool_motion(const ToolOffset& tool, const T (&q_WB)[4],
                                                       const T (&z_W_in_B)[3],
                                                       const T (&w_B)[3]) {
  ToolMotion<T> m;
  rotation_rows_01(q_WB, m.R0, m.R1);
  const T r_B[3] = {broadcast<T>(tool.r_B_m[0]), broadcast<T>(tool.r_B_m[1]),
                    broadcast<T>(tool.r_B_m[2])};
  m.r_W[0] = dot3(m.R0, r_B);
  m.r_W[1] = dot3(m.R1, r_B);
  m.r_W[2] = dot3(z_W_in_B, r_B);
  m.w_W[0] = dot3(m.R0, w_B);
  m.w_W[1] = dot3(m.R1, w_B);
  m.w_W[2] = dot3(z_W_in_B, w_B);
  return m;
}

/// -mu f_n tanh(omega / omega_s): the spin friction torque (N m) about g for a spin rate omega
/// (rad/s) about g; the same about the normal, tanh being odd.
template <class T>
[[gnu::always_inline]] inline T spin_friction(const SurfaceCoefficients<T>& c, const T& f_n,
                                              const T& spin_rate_rad_s) {
  return -c.yaw_friction_coefficient_m * f_n *
         per_lane(T(spin_rate_rad_s / c.yaw_friction_rate_scale_rad_s),
                  [](double x) { return std::tanh(x); });
}

/// The friction anchor of the surface, per lane (FrictionParams): where the tool is held (world
/// frame, m), whether it is set (the tool pressing) and whether the tool slides. Numbers only
/// (1 or 0 for the flags), so that a lane of it is copied and zeroed with the episode's state;
/// all zeros is a tool that touches nothing.
template <class T>
struct FrictionAnchor {
  T point_W_m[3];
  T engaged;  ///< 1 while the tool presses the surface (the anchor is set), else 0
  T sliding;  ///< 1 while the tool slides, else 0
};

/// a minus its part along the unit vector g: the tangential part of a (same units).
template <class T>
[[gnu::always_inline]] inline void tangential_part(const T (&g)[3], const T (&a)[3], T (&out)[3]) {
  const T along = dot3(g, a);
  for (int i = 0; i < 3; ++i) out[i] = a[i] - along * g[i];
}

/// The friction of FrictionParams on the tool at p_T (m) moving at v_T (m/s), pressed with
/// f_n (N), with the anchor a (N, world frame): sticking, the spring-damper's -(k_t e + c_t v_t);
/// sliding, mu_kinetic f_n along it. (A damper force bounded with the spring's let a held tool
/// swing past its breakaway stretch: the damper must act in full while it sticks.)
template <class T>
struct FrictionForce {
  T force_W_N[3];
};

template <class T>
[[gnu::always_inline]] inline FrictionForce<T> friction_force(const SurfaceCoefficients<T>& c,
                                                            const FrictionAnchor<T>& a,
                                                            const T (&p_T_m)[3],
                                                            const T (&v_T_m_s)[3], const T& f_n) {
  const T zero = broadcast<T>(0.0);
  const T one = broadcast<T>(1.0);
  const auto set = a.engaged == one;
  const T offset[3] = {set ? T(p_T_m[0] - a.point_W_m[0]) : zero,
                       set ? T(p_T_m[1] - a.point_W_m[1]) : zero,
                       set ? T(p_T_m[2] - a.point_W_m[2]) : zero};
  T e[3], v_t[3];
  tangential_part(c.into_surface_W, offset, e);
  tangential_part(c.into_surface_W, v_T_m_s, v_t);
  T trial[3];
  for (int i = 0; i < 3; ++i) {
    trial[i] = -(c.friction_stiffness_N_per_m * e[i] + c.friction_damping_N_s_per_m * v_t[i]);
  }
  const auto sliding = (a.sliding == one) & set;
  T scale = one;
  if (any(sliding)) {
    const T norm_sq = dot3(trial, trial);
    const T norm = per_lane(norm_sq, [](double v) { return std::sqrt(v); });
    const T kinetic = c.friction_mu_kinetic * f_n;
    scale = sliding ? (norm_sq > zero ? T(kinetic / norm) : zero) : one;
  }
  FrictionForce<T> out;
  for (int i = 0; i < 3; ++i) out.force_W_N[i] = trial[i] * scale;
  return out;
}

/// The contact law, the one every path calls (Plant, the lanes' RK4 and the tick, for one
/// lane or several): the tool point p_T = p_W + R_WB r_B against the plane. With g the unit
/// vector into the surface, the penetration is d = g . p_T - distance and its rate
/// d_dot = g . v_T; the surface pushes, never pulls: f_n = max(0, k d + c d_dot) while d > 0
/// (Hunt-Crossley lanes: max(0, k d^n (1 + 3/2 alpha d_dot))), on the vehicle along the
/// normal. The torque about the centre of gravity is the force's lever r x F plus the spin
/// friction -mu f_n tanh(omega_n / omega_s) about the normal.
/// Inputs: the centre's position p_W (m) and velocity v_W (m/s), q_WB (x, y, z, w, |q| may
/// differ from 1 in RK4 stages: the rotation of q / |q|), z_W_in_B (the last row of that
/// rotation, which the caller has formed) and the body rates w_B (rad/s). With the tool at the
/// centre (a branch, not another law) the full rotation is only formed for spin friction about
/// a normal that is not vertical. Lanes out of contact get exact zeros (-0 for the force).
/// Written without loops over arrays so that the compiler keeps every number in a register.
/// kCeiling: every lane's surface is a ceiling, normal (0, 0, -1), of the linear law
/// (is_linear_ceiling): the same law with g = (0, 0, 1) written in, so that the paper's ceiling
/// costs and gives what the horizontal ceiling it replaces did. `anchor`: the friction anchor
/// held over the step (friction_force; the general branch only), or null for none.
template <bool kCeiling, class T>
[[gnu::always_inline]] inline ContactWrench<T> contact_wrench(
    const SurfaceCoefficients<T>& c, const ToolOffset& tool, const T (&p_W_m)[3],
    const T (&v_W_m_s)[3], const T (&q_WB)[4], const T (&z_W_in_B)[3],
    const T (&w_B_rad_s)[3], const FrictionAnchor<T>* anchor = nullptr) {
  const T zero = broadcast<T>(0.0);
  const T neutral = -zero;  // -0 in every lane (broadcast(-0.0) would add it to +0: +0)
  const T(&g)[3] = c.into_surface_W;
  ContactWrench<T> out{zero,
                       zero,
                       {neutral, neutral, neutral},
                       {neutral, neutral, neutral},
                       {zero, zero, zero},
                       {neutral, neutral, neutral},
                       {zero, zero, zero},
                       {zero, zero, zero},
                       {{neutral, neutral, neutral},
                        {neutral, neutral, neutral},
                        {neutral, neutral, neutral}}};
  static_assert(kMaxPlanes == 3, "one value per plane above");

  // g . a for a vector a. kCeiling: g = (0, 0, 1) and g . a is a_z, exactly (the general sum
  // gives the same value but for the sign of a zero); with it the horizontal forces are the
  // constant -0, whose additions in plant_rates the compiler drops.
  const auto along_g = [&](const T(&a)[3]) __attribute__((always_inline)) {
    if constexpr (kCeiling) {
      return a[2];
    } else {
      return dot3(g, a);
    }
  };

  const bool at_cg = tool.at_cg;
  ToolMotion<T> m{};
  if (at_cg) {
    out.penetration_m = along_g(p_W_m) - c.distance_m;
  } else {
    m = tool_motion(tool, q_WB, z_W_in_B, w_B_rad_s);
    const T p_T[3] = {p_W_m[0] + m.r_W[0], p_W_m[1] + m.r_W[1], p_W_m[2] + m.r_W[2]};
    out.penetration_m = along_g(p_T) - c.distance_m;
  }
  const auto touching = (out.penetration_m > zero) & (c.stiffness_N_per_m > zero);
  if (!any(touching)) return out;

  // The rate: v_T = v_W + w_W x r_W.
  T v_T[3] = {v_W_m_s[0], v_W_m_s[1], v_W_m_s[2]};
  if (!at_cg) {
    const T(&r)[3] = m.r_W;
    const T(&w)[3] = m.w_W;
    v_T[0] = v_W_m_s[0] + (w[1] * r[2] - w[2] * r[1]);
    v_T[1] = v_W_m_s[1] + (w[2] * r[0] - w[0] * r[2]);
    v_T[2] = v_W_m_s[2] + (w[0] * r[1] - w[1] * r[0]);
  }
  const T rate = along_g(v_T);
  T push = c.stiffness_N_per_m * out.penetration_m + c.damping_N_s_per_m * rate;
  if constexpr (!kCeiling) {  // the ceiling branch is the linear law's (is_linear_ceiling)
    const auto hunt_crossley = touching & (c.hunt_crossley_exponent > zero);
    if (any(hunt_crossley)) {
      // d^n per lane (no lane form of pow); lanes out of contact take 0^n = 0.
      const T d = touching ? out.penetration_m : zero;
      T depth_n = zero;
      for (std::size_t i = 0; i < kLanesOf<T>; ++i) {
        set_lane(depth_n, i, std::pow(lane_value(d, i), lane_value(c.hunt_crossley_exponent, i)));
      }
      const T one = broadcast<T>(1.0);
      push = hunt_crossley ? T(c.stiffness_N_per_m * depth_n *
                               (one + c.hunt_crossley_rate_gain_s_per_m * rate))
                           : push;
    }
  }
  const T f_n = touching ? ((zero < push) ? push : zero) : zero;  // std::max(0, push)
  out.normal_force_N = f_n;
  // -(f_n g): the zero components are -0 (f_n >= 0 and they are +0 in g). A ceiling: -f_n,
  // which is -0 in a lane out of contact (f_n = +0 there).
  if constexpr (kCeiling) {
    out.force_normal_W_N[2] = -f_n;
  } else {
    out.force_normal_W_N[0] = touching ? T(-(f_n * g[0])) : neutral;
    out.force_normal_W_N[1] = touching ? T(-(f_n * g[1])) : neutral;
    out.force_normal_W_N[2] = touching ? T(-(f_n * g[2])) : neutral;
    // Friction along the surface (the general branch: is_linear_ceiling has none).
    const auto gripping = touching & (c.friction_mu_static > zero);
    if (anchor != nullptr && any(gripping)) {
      T p_T[3] = {p_W_m[0], p_W_m[1], p_W_m[2]};
      if (!at_cg) {
        for (int i = 0; i < 3; ++i) p_T[i] = p_W_m[i] + m.r_W[i];
      }
      const FrictionForce<T> friction = friction_force(c, *anchor, p_T, v_T, f_n);
      for (int i = 0; i < 3; ++i) {
        out.force_tangential_W_N[i] = gripping ? friction.force_W_N[i] : neutral;
      }
    }
  }

  const auto rubbing = touching & (c.yaw_friction_coefficient_m > zero);
  if (at_cg) {
    if (!any(rubbing)) return out;
    // g in body axes, R^T g. A vertical normal (a ceiling or a floor) needs only the last row,
    // g_z z_W_in_B: exact, so the ceiling's spin friction keeps the bits of the yaw friction it
    // replaces (the general sum would add +-0 products and can flip the sign of a zero torque).
    T g_B[3] = {z_W_in_B[0], z_W_in_B[1], z_W_in_B[2]};  // a ceiling: g_z = 1
    if constexpr (!kCeiling) {
      for (int i = 0; i < 3; ++i) g_B[i] = g[2] * z_W_in_B[i];
      const auto vertical_lane = (g[0] == zero) & (g[1] == zero);
      T R0[3], R1[3];
      rotation_rows_01(q_WB, R0, R1);
      for (int i = 0; i < 3; ++i) {
        g_B[i] = vertical_lane ? g_B[i]
                               : T((g[0] * R0[i] + g[1] * R1[i]) + g[2] * z_W_in_B[i]);
      }
    }
    const T tau = spin_friction(c, f_n, dot3(g_B, w_B_rad_s));
    out.torque_B_Nm[0] = rubbing ? T(g_B[0] * tau) : zero;
    out.torque_B_Nm[1] = rubbing ? T(g_B[1] * tau) : zero;
    out.torque_B_Nm[2] = rubbing ? T(g_B[2] * tau) : zero;
    return out;
  }

  // Away from the centre: the lever r_W x F and the friction about g, in world axes, then R^T.
  // F: the normal force plus the tangential (-0 where there is none: F_n's bits).
  const T F[3] = {out.force_normal_W_N[0] + out.force_tangential_W_N[0],
                  out.force_normal_W_N[1] + out.force_tangential_W_N[1],
                  out.force_normal_W_N[2] + out.force_tangential_W_N[2]};
  const T(&r)[3] = m.r_W;
  T torque_W[3] = {r[1] * F[2] - r[2] * F[1], r[2] * F[0] - r[0] * F[2],
                   r[0] * F[1] - r[1] * F[0]};
  if (any(rubbing)) {
    const T tau = spin_friction(c, f_n, dot3(g, m.w_W));
    for (int i = 0; i < 3; ++i) {
      torque_W[i] = rubbing ? T(torque_W[i] + g[i] * tau) : torque_W[i];
    }
  }
  for (int i = 0; i < 3; ++i) {
    const T t = (m.R0[i] * torque_W[0] + m.R1[i] * torque_W[1]) + z_W_in_B[i] * torque_W[2];
    out.torque_B_Nm[i] = touching ? t : zero;
  }
  return out;
}

/// The friction anchor after a physics step, at the state it reached (the arguments of
/// contact_wrench). Stick and slip are told by the spring's stretch k_t |e| alone (the
/// elasto-plastic models' bristle deflection; the damper only adds to the force within the
/// bound): the anchor is set where the tool first presses; a sticking tool breaks away when
/// k_t |e| passes mu_static f_n; a sliding one drags the anchor behind it at
/// k_t |e| = mu_kinetic f_n, and sticks again once k_t |e| is within mu_kinetic f_n (it has
/// stopped or turned back); the anchor is cleared when the tool leaves the surface. The
/// general branch's (friction is off on a linear ceiling).
template <class T>
[[gnu::always_inline]] inline void update_friction_anchor(
    const SurfaceCoefficients<T>& c, const ToolOffset& tool, const T (&p_W_m)[3],
    const T (&v_W_m_s)[3], const T (&q_WB)[4], const T (&z_W_in_B)[3],
    const T (&w_B_rad_s)[3], FrictionAnchor<T>& a) {
  const T zero = broadcast<T>(0.0);
  const T one = broadcast<T>(1.0);
  const ContactWrench<T> w =
      contact_wrench<false>(c, tool, p_W_m, v_W_m_s, q_WB, z_W_in_B, w_B_rad_s);
  const auto gripping = (w.normal_force_N > zero) & (c.friction_mu_static > zero);
  if (!any(gripping) && all(a.engaged == zero)) return;
  T p_T[3] = {p_W_m[0], p_W_m[1], p_W_m[2]};
  if (!tool.at_cg) {
    const ToolMotion<T> m = tool_motion(tool, q_WB, z_W_in_B, w_B_rad_s);
    for (int i = 0; i < 3; ++i) p_T[i] = p_W_m[i] + m.r_W[i];
  }
  const T& f_n = w.normal_force_N;
  const auto set = a.engaged == one;
  const T offset[3] = {set ? T(p_T[0] - a.point_W_m[0]) : zero,
                       set ? T(p_T[1] - a.point_W_m[1]) : zero,
                       set ? T(p_T[2] - a.point_W_m[2]) : zero};
  T e[3];
  tangential_part(c.into_surface_W, offset, e);
  const T k = c.friction_stiffness_N_per_m;
  const T stretch_sq = dot3(e, e) * (k * k);
  const T bound_static = c.friction_mu_static * f_n;
  const T bound_kinetic = c.friction_mu_kinetic * f_n;
  const auto slides = (a.sliding == one) | (stretch_sq > bound_static * bound_static);
  // A sliding tool drags the anchor to e' = e mu_kinetic f_n / (k_t |e|); one whose stretch is
  // within mu_kinetic f_n sticks.
  const auto drag = gripping & set & slides & (stretch_sq > bound_kinetic * bound_kinetic);
  T keep = one;
  if (any(drag)) {
    const T stretch = per_lane(stretch_sq, [](double v) { return std::sqrt(v); });
    keep = drag ? T(bound_kinetic / stretch) : one;
  }
  for (int i = 0; i < 3; ++i) {
    const T dragged = p_T[i] - e[i] * keep;
    a.point_W_m[i] = gripping ? (set ? (drag ? dragged : a.point_W_m[i]) : p_T[i]) : zero;
  }
  a.sliding = drag ? one : zero;
  a.engaged = gripping ? one : zero;
}

/// One episode's ContactWrench as the trajectory records it.
inline ContactState contact_state_of(const ContactWrench<double>& f) {
  ContactState c;
  c.penetration_m = f.penetration_m;
  c.normal_force_N = f.normal_force_N;
  const Vec3 normal(f.force_normal_W_N[0], f.force_normal_W_N[1], f.force_normal_W_N[2]);
  c.force_tangential_W_N =
      Vec3(f.force_tangential_W_N[0], f.force_tangential_W_N[1], f.force_tangential_W_N[2]);
  c.force_W_N = normal + c.force_tangential_W_N;
  c.torque_B_Nm = Vec3(f.torque_B_Nm[0], f.torque_B_Nm[1], f.torque_B_Nm[2]);
  c.planes_force_W_N = Vec3(f.planes_force_W_N[0], f.planes_force_W_N[1], f.planes_force_W_N[2]);
  for (std::size_t i = 0; i < kMaxPlanes; ++i) {
    c.planes_normal_force_N[i] = f.planes_normal_force_N[i];
    c.planes_penetration_m[i] = f.planes_penetration_m[i];
    const auto& t = f.planes_force_tangential_W_N[i];
    c.planes_force_tangential_W_N[i] = Vec3(t[0], t[1], t[2]);
  }
  return c;
}

/// contact_wrench of one episode as a ContactState: the state's position, velocity, attitude and
/// body rates, z_W_in_B the last row of q_WB's rotation (formed by the caller), the friction
/// anchor or null.
inline ContactState contact_state(const SurfaceParams& surface, const ToolOffset& tool,
                                  const Vec3& p_W, const Vec3& v_W, const Quat& q_WB,
                                  const Vec3& z_W_in_B, const Vec3& w_B,
                                  const FrictionAnchor<double>* anchor = nullptr) {
  const double p[3] = {p_W.x(), p_W.y(), p_W.z()};
  const double v[3] = {v_W.x(), v_W.y(), v_W.z()};
  const double q[4] = {q_WB.x(), q_WB.y(), q_WB.z(), q_WB.w()};
  const double z[3] = {z_W_in_B.x(), z_W_in_B.y(), z_W_in_B.z()};
  const double w[3] = {w_B.x(), w_B.y(), w_B.z()};
  const SurfaceCoefficients<double> coefficients = coefficients_of(surface);
  return contact_state_of(is_linear_ceiling(coefficients)
                              ? contact_wrench<true>(coefficients, tool, p, v, q, z, w)
                              : contact_wrench<false>(coefficients, tool, p, v, q, z, w, anchor));
}

/// contact_state with the rotation's last row formed from q_WB (tests, tools).
inline ContactState contact_state(const SurfaceParams& surface, const Vec3& tool_offset_B_m,
                                  const Vec3& p_W, const Vec3& v_W, const Quat& q_WB,
                                  const Vec3& w_B) {
  return contact_state(surface, tool_offset_of(tool_offset_B_m), p_W, v_W, q_WB,
                       rotation_of(q_WB).row(2).transpose(), w_B);
}

}  // namespace quadforce
