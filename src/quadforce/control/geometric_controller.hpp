// The geometric tracking controller on SE(3) (not in the paper; Lee, Leok and McClamroch,
// "Geometric tracking control of a quadrotor UAV on SE(3)", CDC 2010;
// docs/controllers.md#geometric-controller-se3), and the paper's force loop acting along the
// surface normal in front of it: controller.kind geometric.
//
// Frames and units (docs/conventions.md): world W z up, body B x forward, y left, z up; R = R_WB
// maps B into W; Omega = w_B (rad/s) in B; SI units. The law tracks the point p_T = p + R r_B,
// r_B the tool offset (the centre of gravity p for r_B = 0: Lee et al.'s law exactly), whose
// velocity is v_T = v + R (Omega x r_B). With e3 = (0, 0, 1):
//   e_x = p_T - p_d,  e_v = v_T - v_d                               (m, m/s, in W)
//   F_d = -k_x e_x - k_v e_v + m g e3 + m a_d + F_n                 (N, in W)
// where F_n is the force loop's feed-forward along -n (hybrid mode only, else 0). The thrust
// direction b3_d = F_d / |F_d|, its angle to e3 bounded by max_tilt (the direction is tilted
// back toward e3 in the vertical plane of F_d; the thrust magnitude below still projects the
// unlimited F_d). With b1_c = (cos psi_d, sin psi_d, 0):
//   b2_d = b3_d x b1_c / |b3_d x b1_c|,  b1_d = b2_d x b3_d,  R_d = [b1_d b2_d b3_d]
//   f = F_d . R e3                                                  (N, along z_B)
//   e_R = 1/2 vee(R_d^T R - R^T R_d),  e_Omega = Omega - R^T R_d Omega_d
//   M = -k_R e_R - k_Omega e_Omega + Omega x J Omega
//       - J (hat(Omega) R^T R_d Omega_d - R^T R_d dOmega_d)          (N m, in B)
// and the rotor forces C_R [f, M] through the paper's rotor matrix (eq. 2; the flight
// controller's columns, flight_controller_coefficients). Omega_d and dOmega_d (R_d's angular
// velocity and acceleration, in the frame of R_d) are inputs: a caller that knows its
// reference's derivatives gives them; the scenario kind gives 0 with v_d = a_d = 0 (its
// schedules give positions only; see docs).
//
// The force loop (control/force_controller.hpp, force_control_law, every mode of the
// `force_control` keys) acts on the coordinate s = -n . p_T of the tracked point along -n
// (toward the surface; for the paper's ceiling n = (0, 0, -1) it is the altitude z, and the
// surface sits at s = its distance). It corrects s_d = -n . p_ref, and the corrected s_cmd moves
// the position reference along -n: p_d = p_ref - (s_cmd - s_d) n. The hybrid mode's thrust
// feed-forward is the force F_n = -n f_ff. n is the controller's model of the surface.
#pragma once

#include <cmath>

#include "quadforce/control/controller.hpp"
#include "quadforce/control/flight_controller.hpp"
#include "quadforce/control/force_controller.hpp"
#include "quadforce/model/number.hpp"

namespace quadforce {

/// The SE(3) law's gains (controller.params of kind geometric). The defaults are those of the
/// paper's vehicle (m = 1 kg, J = diag(0.0128, 0.0128, 0.0232) kg m^2; docs/controllers.md):
/// k_x = m w_x^2, k_v = 2 zeta_x m w_x with w_x = 4 rad/s, zeta_x = 1 (critically damped
/// translation, attitude taken as instantaneous), and k_R = J_xx w_R^2, k_Omega = 2 zeta_R J_xx
/// w_R with w_R = 20 rad/s (five times w_x), zeta_R = 1 about roll and pitch.
struct GeometricGains {
  double k_x_N_per_m = 16.0;            ///< position error to force (N/m)
  double k_v_N_s_per_m = 8.0;           ///< velocity error to force (N s/m)
  double k_R_Nm_per_rad = 5.12;         ///< attitude error e_R to moment (N m per unit of e_R)
  double k_Omega_Nm_s_per_rad = 0.512;  ///< rate error to moment (N m s/rad)
  /// The largest angle between the thrust direction b3_d and the vertical (rad), in (0, pi/2).
  double max_tilt_rad = 0.6;
};

/// What the geometric controller knows of the vehicle and the surface.
struct GeometricControllerModel {
  /// m, g, l, C (the rotor matrix C_R of eq. 2); its tool_offset_B_m is r_B, the point the law
  /// tracks (p_T = p + R r_B), and its surface_normal_W the n along which the force loop acts.
  FlightControllerModel flight;
  double inertia_kg_m2[3] = {0.0128, 0.0128, 0.0232};  ///< J's diagonal, body x, y, z (kg m^2)
};

/// The SE(3) law's numbers per lane.
template <class T>
struct GeometricCoefficients {
  T k_x, k_v, k_R, k_Omega;
  T mass_kg, gravity_m_s2;
  T inertia_kg_m2[3];
  T tool_offset_B_m[3];  ///< r_B: the tracked point (0: the centre of gravity)
  T cos_max_tilt, sin_max_tilt;
  /// C_R of eq. (2) by columns (FlightControllerCoefficients::rotor_matrix_columns).
  T rotor_matrix_columns[4][4];
};

/// The references of one update, per lane (W; Omega_d and dOmega_d in the frame of R_d).
template <class T>
struct GeometricReference {
  T p_W_m[3];
  T v_W_m_s[3];
  T a_W_m_s2[3];
  T yaw_rad;  ///< the heading psi_d of b1_c (rad)
  T w_d_rad_s[3];
  T w_d_dot_rad_s2[3];
};

/// What one update of the SE(3) law gives, per lane.
template <class T>
struct GeometricLawOutput {
  T F_d_W_N[3];  ///< the desired force, before the tilt limit (N, W)
  T b3_d_W[3];   ///< the thrust direction asked for, after the tilt limit
  T e_R[3];      ///< the attitude error (B)
  T U[4];        ///< [f (N), M_x, M_y, M_z (N m, B)]
  T rotor_forces_N[4];
};

/// R_WB of the flat state's q = (x, y, z, w) (x[6..9]), by columns: R[j] = R e_j.
template <class T>
[[gnu::always_inline]] inline void rotation_columns(const T* x, T (&R)[3][3]) {
  const T one = broadcast<T>(1.0);
  const T qx = x[6], qy = x[7], qz = x[8], qw = x[9];
  R[0][0] = one - 2.0 * (qy * qy + qz * qz);
  R[0][1] = 2.0 * (qx * qy + qw * qz);
  R[0][2] = 2.0 * (qx * qz - qw * qy);
  R[1][0] = 2.0 * (qx * qy - qw * qz);
  R[1][1] = one - 2.0 * (qx * qx + qz * qz);
  R[1][2] = 2.0 * (qy * qz + qw * qx);
  R[2][0] = 2.0 * (qx * qz + qw * qy);
  R[2][1] = 2.0 * (qy * qz - qw * qx);
  R[2][2] = one - 2.0 * (qx * qx + qy * qy);
}

/// The tracked point p_T = p + R r_B (m, W) and its velocity v_T = v + R (Omega x r_B) (m/s, W)
/// at the flat state x with R its rotation's columns.
template <class T>
[[gnu::always_inline]] inline void tracked_point(const T* r_B, const T* x, const T (&R)[3][3],
                                                 T (&p_T)[3], T (&v_T)[3]) {
  const T* w = x + 10;
  const T w_x_r[3] = {w[1] * r_B[2] - w[2] * r_B[1], w[2] * r_B[0] - w[0] * r_B[2],
                      w[0] * r_B[1] - w[1] * r_B[0]};
  for (int i = 0; i < 3; ++i) {
    p_T[i] = x[i] + ((R[0][i] * r_B[0] + R[1][i] * r_B[1]) + R[2][i] * r_B[2]);
    v_T[i] = x[3 + i] + ((R[0][i] * w_x_r[0] + R[1][i] * w_x_r[1]) + R[2][i] * w_x_r[2]);
  }
}

/// One update of the SE(3) law at the flat state x (model/plant_rates.hpp: p_W 0-2, v_W 3-5, q_WB
/// x, y, z, w 6-9, w_B 10-12) with an extra force F_n (N, W) added to F_d. No allocation, no
/// I/O; written once for one lane or several.
template <class T>
[[gnu::always_inline]] inline GeometricLawOutput<T> geometric_law(
    const GeometricCoefficients<T>& c, const T* x, const GeometricReference<T>& r,
    const T (&extra_force_W_N)[3]) {
  const T zero = broadcast<T>(0.0);
  const T one = broadcast<T>(1.0);
  const auto root = [](const T& v) { return per_lane(v, [](double u) { return std::sqrt(u); }); };
  GeometricLawOutput<T> out;

  T R[3][3];  // R_WB by columns
  rotation_columns(x, R);
  const T* w = x + 10;
  T p_T[3], v_T[3];
  tracked_point(c.tool_offset_B_m, x, R, p_T, v_T);

  // The desired force.
  for (int i = 0; i < 3; ++i) {
    const T e_x = p_T[i] - r.p_W_m[i];
    const T e_v = v_T[i] - r.v_W_m_s[i];
    out.F_d_W_N[i] =
        ((-c.k_x * e_x - c.k_v * e_v) + c.mass_kg * r.a_W_m_s2[i]) + extra_force_W_N[i];
  }
  out.F_d_W_N[2] = out.F_d_W_N[2] + c.mass_kg * c.gravity_m_s2;
  const T* F = out.F_d_W_N;

  // The thrust direction, its tilt bounded: where F_d leans more than max_tilt from e3 (or
  // vanishes), b3_d = (sin max_tilt h, cos max_tilt) with h F_d's horizontal direction (e3 if
  // F_d has none).
  const T horizontal_sq = F[0] * F[0] + F[1] * F[1];
  const T norm_sq = horizontal_sq + F[2] * F[2];
  const T norm = root(norm_sq);
  const T horizontal = root(horizontal_sq);
  const Mask<T> tilted = F[2] <= c.cos_max_tilt * norm;  // also where F_d = 0
  const Mask<T> leaning = horizontal > zero;
  const T h_scale = select(leaning, T(c.sin_max_tilt / select(leaning, horizontal, one)), zero);
  const T up = select(leaning, c.cos_max_tilt, one);
  const T inverse_norm = one / select(norm > zero, norm, one);
  out.b3_d_W[0] = select(tilted, T(F[0] * h_scale), T(F[0] * inverse_norm));
  out.b3_d_W[1] = select(tilted, T(F[1] * h_scale), T(F[1] * inverse_norm));
  out.b3_d_W[2] = select(tilted, up, T(F[2] * inverse_norm));
  const T* b3 = out.b3_d_W;

  // R_d = [b1_d b2_d b3_d]: b2_d = b3_d x b1_c normalised, b1_d = b2_d x b3_d.
  const T b1c_x = per_lane(r.yaw_rad, [](double v) { return std::cos(v); });
  const T b1c_y = per_lane(r.yaw_rad, [](double v) { return std::sin(v); });
  T b2[3] = {-b3[2] * b1c_y, b3[2] * b1c_x, b3[0] * b1c_y - b3[1] * b1c_x};
  const T b2_inverse_norm = one / root(T(b2[0] * b2[0] + b2[1] * b2[1] + b2[2] * b2[2]));
  for (T& v : b2) v = v * b2_inverse_norm;
  const T b1[3] = {b2[1] * b3[2] - b2[2] * b3[1], b2[2] * b3[0] - b2[0] * b3[2],
                   b2[0] * b3[1] - b2[1] * b3[0]};
  const T* const Rd[3] = {b1, b2, b3};  // columns of R_d

  // A = R_d^T R: A_ij = b_i . r_j. Then R^T R_d = A^T.
  T A[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      A[i][j] = (Rd[i][0] * R[j][0] + Rd[i][1] * R[j][1]) + Rd[i][2] * R[j][2];
    }
  }
  out.e_R[0] = 0.5 * (A[2][1] - A[1][2]);
  out.e_R[1] = 0.5 * (A[0][2] - A[2][0]);
  out.e_R[2] = 0.5 * (A[1][0] - A[0][1]);

  // R^T R_d Omega_d and R^T R_d dOmega_d, in B.
  T w_ref[3], w_ref_dot[3];
  for (int i = 0; i < 3; ++i) {
    w_ref[i] = (A[0][i] * r.w_d_rad_s[0] + A[1][i] * r.w_d_rad_s[1]) + A[2][i] * r.w_d_rad_s[2];
    w_ref_dot[i] = (A[0][i] * r.w_d_dot_rad_s2[0] + A[1][i] * r.w_d_dot_rad_s2[1]) +
                   A[2][i] * r.w_d_dot_rad_s2[2];
  }
  const T* J = c.inertia_kg_m2;
  const T Jw[3] = {J[0] * w[0], J[1] * w[1], J[2] * w[2]};
  // Omega x J Omega and hat(Omega) R^T R_d Omega_d.
  const T gyro[3] = {w[1] * Jw[2] - w[2] * Jw[1], w[2] * Jw[0] - w[0] * Jw[2],
                     w[0] * Jw[1] - w[1] * Jw[0]};
  const T transport[3] = {w[1] * w_ref[2] - w[2] * w_ref[1], w[2] * w_ref[0] - w[0] * w_ref[2],
                          w[0] * w_ref[1] - w[1] * w_ref[0]};

  out.U[0] = (F[0] * R[2][0] + F[1] * R[2][1]) + F[2] * R[2][2];
  for (int i = 0; i < 3; ++i) {
    const T e_w = w[i] - w_ref[i];
    out.U[1 + i] = ((-c.k_R * out.e_R[i] - c.k_Omega * e_w) + gyro[i]) -
                   J[i] * (transport[i] - w_ref_dot[i]);
  }
  const auto& C = c.rotor_matrix_columns;
  for (int i = 0; i < 4; ++i) {
    out.rotor_forces_N[i] =
        ((C[0][i] * out.U[0] + C[1][i] * out.U[1]) + C[2][i] * out.U[2]) + C[3][i] * out.U[3];
  }
  return out;
}

/// The geometric controller's closed loop per lane: the SE(3) law, the force loop and the
/// surface normal n (W).
template <class T>
struct GeometricLoopCoefficients {
  GeometricCoefficients<T> law;
  ForceControlCoefficients<T> force;
  T normal_W[3];
};

template <class T>
struct GeometricLoopMemory {
  ForceControlMemory<T> force;
};

/// The measured force and the references of one update of the closed loop, per lane.
template <class T>
struct GeometricLoopSignals {
  T p_ref_W_m[3];     ///< the scheduled position reference (m, W)
  T yaw_ref_rad;      ///< psi_d (rad)
  T f_measured_N;     ///< f_e (N, compressive positive)
  T f_desired_N;      ///< f_d (N)
};

template <class T>
struct GeometricLoopOutput {
  BasicForceControlOutput<T> force;  ///< z_c_m, z_cmd_m: along -n (s, m)
  GeometricLawOutput<T> law;
};

/// One update of the force loop along n in front of the SE(3) law, with v_d = a_d = 0 and
/// Omega_d = dOmega_d = 0 (a set-point or a schedule's position; docs/controllers.md). Time:
/// double, or T for lanes at times of their own.
template <class T, class Time = double>
[[gnu::always_inline]] inline GeometricLoopOutput<T> geometric_loop_law(
    const GeometricLoopCoefficients<T>& c, const ForceControlStructure& structure,
    GeometricLoopMemory<T>& m, const Time& t_s, const T* x, const GeometricLoopSignals<T>& s) {
  const T* n = c.normal_W;
  // s = -n . p: the coordinate toward the surface (the altitude under the ceiling).
  const T s_d = -((n[0] * s.p_ref_W_m[0] + n[1] * s.p_ref_W_m[1]) + n[2] * s.p_ref_W_m[2]);
  T R[3][3];
  rotation_columns(x, R);
  T p_T[3], v_T[3];
  tracked_point(c.law.tool_offset_B_m, x, R, p_T, v_T);
  const T s_m = -((n[0] * p_T[0] + n[1] * p_T[1]) + n[2] * p_T[2]);
  const T s_rate = -((n[0] * v_T[0] + n[1] * v_T[1]) + n[2] * v_T[2]);
  GeometricLoopOutput<T> out;
  out.force = force_control_law(c.force, structure, m.force, t_s, s_d, s.f_measured_N,
                                s.f_desired_N, s_m, s_rate);
  const T zero = broadcast<T>(0.0);
  GeometricReference<T> r{};
  T extra[3];
  const T shift = out.force.z_cmd_m - s_d;
  for (int i = 0; i < 3; ++i) {
    r.p_W_m[i] = s.p_ref_W_m[i] - shift * n[i];
    r.v_W_m_s[i] = zero;
    r.a_W_m_s2[i] = zero;
    r.w_d_rad_s[i] = zero;
    r.w_d_dot_rad_s2[i] = zero;
    extra[i] = -out.force.thrust_feedforward_N * n[i];
  }
  r.yaw_rad = s.yaw_ref_rad;
  out.law = geometric_law(c.law, x, r, extra);
  return out;
}

/// The SE(3) law's numbers of its gains and model (C_R from l and C).
GeometricCoefficients<double> geometric_coefficients(const GeometricGains& gains,
                                                     const GeometricControllerModel& model);

/// Everything the geometric controller kind is built from.
struct GeometricControllerParams {
  GeometricGains gains;
  GeometricControllerModel model;
  ForceControlParams force_control;  ///< the force loop, along n
  double control_dt_s = 0.001;       ///< the update period (s)
};

/// Why the parameters cannot make a controller: the scenario key and what was expected (static
/// strings), or key == nullptr.
struct GeometricControllerIssue {
  const char* key = nullptr;
  const char* text = nullptr;
  explicit operator bool() const noexcept { return key != nullptr; }
};

/// controller.kind geometric: geometric_loop_law on one lane. Its signals: z_c_m and z_cmd_m
/// are the force loop's correction and reference along -n (m).
class GeometricController final : public Controller {
 public:
  /// What the constructor refuses; never throws. The force loop's own keys are checked by
  /// PaperController::diagnose's rules (kinds/geometric_kind.cpp).
  static GeometricControllerIssue diagnose(const GeometricControllerParams& params) noexcept;
  /// Throws std::invalid_argument "KEY: expected ..." for what diagnose() refuses.
  explicit GeometricController(const GeometricControllerParams& params);

  void reset() noexcept override { memory_ = {}; }
  void update(const ControllerInput& in, double dt_s, ControllerOutput& out) noexcept override;

  const GeometricLoopCoefficients<double>& coefficients() const { return coefficients_; }
  const ForceControlStructure& structure() const { return structure_; }

 private:
  GeometricLoopCoefficients<double> coefficients_{};
  ForceControlStructure structure_;
  GeometricLoopMemory<double> memory_{};
};

/// The closed loop's numbers (throws std::invalid_argument as the constructor does).
GeometricLoopCoefficients<double> geometric_loop_coefficients(const GeometricControllerParams& p);

/// The flat state (p_W, v_W, q_WB x y z w, w_B) of a controller input.
inline void flat_state_of(const ControllerInput& in, double (&x)[13]) {
  for (int i = 0; i < 3; ++i) {
    x[i] = in.p_W_m[i];
    x[3 + i] = in.v_W_m_s[i];
    x[10 + i] = in.w_B_rad_s[i];
  }
  for (int i = 0; i < 4; ++i) x[6 + i] = in.q_WB[i];
}

}  // namespace quadforce
