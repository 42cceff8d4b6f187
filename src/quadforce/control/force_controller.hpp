// The position-based force control outer loop of section 3 (eq. 7-13): an admittance filter
// turns the measured contact force into a correction of the altitude reference.
#pragma once

#include <cmath>
#include <limits>

#include "quadforce/control/admittance_filter.hpp"
#include "quadforce/control/pid.hpp"
#include "quadforce/model/number.hpp"

namespace quadforce {

enum class ForceControlMode {
  /// No outer loop: the altitude loop tracks the scheduled reference.
  kNone,
  /// eq. (9), Q_0: z_c = -Q(s) f_e. The vehicle yields to the force like an impedance.
  kForce,
  /// eq. (10)-(13), Q_i: z_c = Q(s) (f_d - f_e), z'_d = z_d + z_c (eq. 12). See
  /// docs/equations.md for the sign: it raises the reference while the force is too small.
  kForceError,
  /// eq. (8): once engaged, the reference becomes z_r = z_e + f_d / k_eff with
  /// k_eff = k k_e / (k + k_e) from the assumed z_e, k_e, and z_c = -Q(s) f_e as in kForce.
  kImpedanceReference,
  /// Not in the paper (docs/controllers.md): a guarded approach toward the assumed ceiling until
  /// contact, then thrust feed-forward of a ramped force reference f_r, contact damping and an
  /// altitude reference at the equilibrium the online stiffness estimate predicts, with an
  /// integral admittance 1/(b s) on the residual f_r - f_e whose b is adapted to the estimate.
  kHybrid,
};

/// Which sign eq. (12) gives the filter output in kForceError.
enum class CorrectionSign {
  /// z_c = -eps_z = Q(s) (f_d - f_e): the reference rises while the force is too small
  /// (derived from eq. 10-11 in docs/equations.md; the default).
  kRaiseOnDeficit,
  /// z_c = eps_z = Q(s) (f_e - f_d): eq. (12) with eq. (13)'s output added verbatim. The
  /// reference falls while the force is too small; kept to show what that reading does.
  kLiteralEpsilon,
};

/// When the filter starts acting; before that z_c = 0 and the filter state stays at rest.
enum class EngageMode {
  kOnContact,  ///< at the first control update whose measured force exceeds the threshold
  kAtTime,     ///< at the first control update at or after the given time
  kAlways,     ///< from the first control update
};

/// The numbers of kHybrid (docs/controllers.md). The ceiling it expects and the stiffness it
/// starts from are ForceControlParams' assumed_ceiling_height_m and assumed_stiffness_N_per_m.
struct HybridForceParams {
  /// The true ceiling is within +- this of the assumed height (m); the climb slows to
  /// contact_speed below that band.
  double search_range_m = 0.05;
  double approach_speed_m_s = 0.5;  ///< climb speed limit of the reference far from it (m/s)
  double contact_speed_m_s = 0.04;  ///< speed limit of the reference within the band (m/s)
  /// Below the band, the limit falls linearly from approach to contact speed over this (m).
  double braking_distance_m = 0.5;
  double force_ramp_s = 0.3;  ///< f_r rises from 0 to f_d over this after first contact (s)
  /// Time constant of the residual loop (s): b = (tau - T_d) k_s(k^), k_s = m k_p k^ /
  /// (m k_p + k^), T_d = k_d / k_p with the derivative on the error (0 on the measurement).
  double residual_time_constant_s = 1.0;
  double estimation_window_s = 0.05;  ///< forgetting time of the stiffness estimator (s)
  /// Damping ratio the contact mode is given: c = 2 zeta sqrt(m (k^ + m k_p)) in all, of which
  /// the altitude PID's derivative supplies m k_d and the feed-forward the rest.
  double damping_ratio = 1.0;
  bool estimate_stiffness = true;  ///< false: k^ stays the assumed stiffness
};

/// Bounds of the stiffness estimate (N/m): far outside every surface the model is used for
/// (foam to concrete is 1e2 to 1e5), they only keep a wild first estimate finite.
inline constexpr double kHybridStiffnessMin_N_per_m = 1.0;
inline constexpr double kHybridStiffnessMax_N_per_m = 1e9;
/// The estimator uses its ratio once the summed squared motion exceeds (1 um)^2.
inline constexpr double kHybridExcitation_m2 = 1e-12;

/// T_d = k_d / k_p when the altitude PID differentiates the error (0 on the measurement): the
/// lead that the PID's derivative adds to kHybrid's residual loop (docs/controllers.md).
inline double hybrid_derivative_lead_s(const PidGains& altitude, DerivativeSource derivative) {
  return derivative == DerivativeSource::kError && altitude.kp > 0.0 ? altitude.kd / altitude.kp
                                                                      : 0.0;
}

struct ForceControlParams {
  ForceControlMode mode = ForceControlMode::kNone;
  AdmittanceParams filter;
  CorrectionSign correction_sign = CorrectionSign::kRaiseOnDeficit;  ///< kForceError only
  EngageMode engage = EngageMode::kOnContact;
  double engage_threshold_N = 0.0;  ///< for kOnContact: force strictly above this (N)
  double engage_time_s = 0.0;       ///< for kAtTime (s)
  /// Bounds on z_c (m); the filter state itself is not clamped.
  double correction_min_m = -std::numeric_limits<double>::infinity();
  double correction_max_m = std::numeric_limits<double>::infinity();
  /// The environment the controller believes in, for kImpedanceReference (eq. 8). In a
  /// scenario file they default to the resolved environment.surface values; these initialisers
  /// equal SurfaceParams{}'s (distance 5 m, stiffness 1000 N/m).
  double assumed_ceiling_height_m = 5.0;
  double assumed_stiffness_N_per_m = 1000.0;
  HybridForceParams hybrid;  ///< kHybrid only
};

/// A force loop's output per lane.
template <class T>
struct BasicForceControlOutput {
  T z_c_m{};    ///< correction (m): filter output after the bounds
  T z_cmd_m{};  ///< reference the altitude loop tracks (m)
  Mask<T> engaged{};
  /// kHybrid: the vertical force (N, world z) added to the thrust's m (u_z + g); 0 otherwise.
  T thrust_feedforward_N{};
};
using ForceControlOutput = BasicForceControlOutput<double>;

/// What changes the force loop's law rather than its numbers (the same in every lane).
struct ForceControlStructure {
  ForceControlMode mode = ForceControlMode::kNone;
  CorrectionSign correction_sign = CorrectionSign::kRaiseOnDeficit;
  EngageMode engage = EngageMode::kOnContact;
  bool operator==(const ForceControlStructure&) const = default;
};

/// The force loop's numbers per lane, SI units as in ForceControlParams.
template <class T>
struct ForceControlCoefficients {
  AdmittanceCoefficients<T> filter;
  T engage_threshold_N, engage_time_s;
  T correction_min_m, correction_max_m;
  T assumed_ceiling_height_m;
  T k_eff_N_per_m;  ///< k k_e / (k + k_e) of eq. (8), the filter spring and the assumed ceiling
  /// kHybrid, per control period dt: the band's lower edge (m), 1 / braking distance (1/m),
  /// the reference's largest steps (m) far and near, the ramp's step (dt / T_ramp), the
  /// estimator's forgetting factor exp(-dt / T_est), dt / (tau - T_d) (T_d = k_d / k_p with
  /// the derivative on the error, whose lead adds T_d to the residual loop's time constant;
  /// else 0), the vehicle's m (kg), m k_p (N/m) and m k_d (N s/m) of the altitude PID, and
  /// 2 zeta.
  T band_low_m, inverse_braking_distance_per_m, approach_step_m, contact_step_m;
  T ramp_step, forgetting, residual_gain_dt, prior_stiffness_N_per_m;
  T mass_kg, position_stiffness_N_per_m, position_damping_N_s_per_m, two_zeta;
  T estimate_stiffness;  ///< 1 or 0
};

/// kHybrid's state: the guarded reference, the ramp, the estimator and the residual integral.
template <class T>
struct HybridForceMemory {
  Mask<T> started{};  ///< z_guard holds the altitude of the first update
  T z_guard_m{};      ///< the rate-limited approach reference (m)
  T ramp{};           ///< f_r / f_d, 0 to 1
  T z_previous_m{}, f_previous_N{};  ///< the last update's measurements, once engaged
  T sum_df_dz{}, sum_dz2{};          ///< forgetting sums of the increments (N m, m^2)
  T stiffness_N_per_m{};             ///< k^ (set at engagement to the prior)
  T z_c_m{};                         ///< the residual integral (m)
  T z_surface_m{};                   ///< z^_e: the altitude at first contact (m)
};

template <class T>
struct ForceControlMemory {
  AdmittanceMemory<T> filter;  ///< at rest until engaged
  Mask<T> engaged{};
  HybridForceMemory<T> hybrid;
};

/// One control update of kHybrid (docs/controllers.md) with the measured altitude z (m) and
/// its rate (m/s), the scheduled altitude z_d (m), the measured force f_e and the desired f_d
/// (N); `m.engaged` already updated for this update, `was_engaged` as before it.
template <class T>
[[gnu::always_inline]] inline BasicForceControlOutput<T> hybrid_force_law(
    const ForceControlCoefficients<T>& c, ForceControlMemory<T>& m, const Mask<T>& was_engaged,
    const T& z_m, const T& z_rate_m_s, const T& z_d_m, const T& f_measured_N,
    const T& f_desired_N) {
  HybridForceMemory<T>& h = m.hybrid;
  BasicForceControlOutput<T> out;
  out.engaged = m.engaged;
  if (!all(h.started)) {
    h.z_guard_m = select(h.started, h.z_guard_m, z_m);
    h.started = h.started == h.started;
  }
  const T zero = broadcast<T>(0.0);
  const T one = broadcast<T>(1.0);
  if (!all(m.engaged)) {
    // The guarded approach: the reference moves toward z_d, climbing at most at the speed
    // limit of where it is (falling linearly to the contact speed at the band's lower edge).
    const T far = clamp_lanes(T((c.band_low_m - h.z_guard_m) * c.inverse_braking_distance_per_m),
                              zero, one);
    const T up = c.contact_step_m + (c.approach_step_m - c.contact_step_m) * far;
    const T z_guard = h.z_guard_m + clamp_lanes(T(z_d_m - h.z_guard_m), T(-c.approach_step_m), up);
    h.z_guard_m = select(m.engaged, h.z_guard_m, z_guard);
    out.z_cmd_m = h.z_guard_m;
  }
  if (!any(m.engaged)) return out;

  // Engaged lanes. At the first engaged update the estimator starts from the prior.
  const Mask<T> starting = m.engaged & (was_engaged == Mask<T>{});
  if (any(starting)) {
    // The ceiling's height is where the force appeared (the estimate z^_e); the residual
    // integral starts at the approach reference's offset from it, so that the reference, and
    // with it the thrust, does not step.
    h.z_previous_m = select(starting, z_m, h.z_previous_m);
    h.f_previous_N = select(starting, f_measured_N, h.f_previous_N);
    h.stiffness_N_per_m = select(starting, c.prior_stiffness_N_per_m, h.stiffness_N_per_m);
    h.z_surface_m = select(starting, z_m, h.z_surface_m);
    h.z_c_m = select(starting, T(h.z_guard_m - z_m), h.z_c_m);
  }
  HybridForceMemory<T> e = h;
  e.ramp = clamp_lanes(T(h.ramp + c.ramp_step), zero, one);
  const T f_ref_N = f_desired_N * e.ramp;
  // k^ = sum(df dz) / sum(dz^2) with forgetting: the force's slope over the motion, blind to
  // the ceiling's height. Held while the vehicle does not move (too little excitation).
  const T dz = z_m - h.z_previous_m;
  const T df = f_measured_N - h.f_previous_N;
  e.sum_df_dz = c.forgetting * h.sum_df_dz + df * dz;
  e.sum_dz2 = c.forgetting * h.sum_dz2 + dz * dz;
  e.z_previous_m = z_m;
  e.f_previous_N = f_measured_N;
  const Mask<T> excited = (e.sum_dz2 > broadcast<T>(kHybridExcitation_m2)) &
                          (c.estimate_stiffness > zero);
  const T ratio = clamp_lanes(T(e.sum_df_dz / select(excited, e.sum_dz2, one)),
                              broadcast<T>(kHybridStiffnessMin_N_per_m),
                              broadcast<T>(kHybridStiffnessMax_N_per_m));
  e.stiffness_N_per_m = select(excited, ratio, h.stiffness_N_per_m);
  const T k_hat = e.stiffness_N_per_m;
  // The residual integral 1/(b s) with b = tau k_s(k^): the residual loop keeps its time
  // constant tau whatever the stiffness.
  const T k_s = c.position_stiffness_N_per_m * k_hat / (c.position_stiffness_N_per_m + k_hat);
  e.z_c_m = clamp_lanes(T(h.z_c_m + c.residual_gain_dt / k_s * (f_ref_N - f_measured_N)),
                        c.correction_min_m, c.correction_max_m);
  // The reference: the equilibrium the estimates predict for f_r, z^_e + f_r / k^, plus the
  // residual correction.
  const T z_cmd = h.z_surface_m + f_ref_N / k_hat + e.z_c_m;
  // Damping of the contact mode: what the PID's derivative lacks of 2 zeta sqrt(m (k^ + m k_p)).
  const T wanted = c.two_zeta * per_lane(T(c.mass_kg * (k_hat + c.position_stiffness_N_per_m)),
                                         [](double v) { return std::sqrt(v); });
  const T extra = wanted - c.position_damping_N_s_per_m;
  const T damping = select(extra > zero, extra, zero);
  const T feedforward = f_ref_N - damping * z_rate_m_s;

  h.ramp = select(m.engaged, e.ramp, h.ramp);
  h.sum_df_dz = select(m.engaged, e.sum_df_dz, h.sum_df_dz);
  h.sum_dz2 = select(m.engaged, e.sum_dz2, h.sum_dz2);
  h.z_previous_m = select(m.engaged, e.z_previous_m, h.z_previous_m);
  h.f_previous_N = select(m.engaged, e.f_previous_N, h.f_previous_N);
  h.stiffness_N_per_m = select(m.engaged, e.stiffness_N_per_m, h.stiffness_N_per_m);
  h.z_c_m = select(m.engaged, e.z_c_m, h.z_c_m);
  out.z_c_m = select(m.engaged, e.z_c_m, zero);
  out.z_cmd_m = select(m.engaged, z_cmd, out.z_cmd_m);
  out.thrust_feedforward_N = select(m.engaged, feedforward, zero);
  return out;
}

/// One control update of the outer loop at time t_s with scheduled altitude z_d (m), measured
/// force f_e (N, compressive positive), desired force f_d (N), and the measured altitude z (m)
/// and its rate (m/s) (kHybrid reads them). Written once for one lane or
/// several; a lane not yet engaged gives z_c = 0, z_cmd = z_d and leaves its filter at rest.
/// Time: double (every lane at one time) or T (lanes at times of their own).
template <class T, class Time = double>
[[gnu::always_inline]] inline BasicForceControlOutput<T> force_control_law(
    const ForceControlCoefficients<T>& c, ForceControlStructure structure,
    ForceControlMemory<T>& m, const Time& t_s, const T& z_d_m, const T& f_measured_N,
    const T& f_desired_N, const T& z_m, const T& z_rate_m_s) {
  BasicForceControlOutput<T> out;
  out.z_cmd_m = z_d_m;
  if (structure.mode == ForceControlMode::kNone) return out;

  const Mask<T> was_engaged = m.engaged;
  if (!all(m.engaged)) {  // engagement latches
    switch (structure.engage) {
      case EngageMode::kOnContact: m.engaged |= f_measured_N > c.engage_threshold_N; break;
      case EngageMode::kAtTime: m.engaged |= as_lanes<T>(t_s) >= c.engage_time_s; break;
      case EngageMode::kAlways: m.engaged = m.engaged == m.engaged; break;
    }
  }
  if (structure.mode == ForceControlMode::kHybrid) {
    return hybrid_force_law(c, m, was_engaged, z_m, z_rate_m_s, z_d_m, f_measured_N,
                            f_desired_N);
  }
  out.engaged = m.engaged;
  if (!any(m.engaged)) return out;

  // Every mode yields: z_c = -Q(s) u. In kForce and kImpedanceReference u = f_e and Q's
  // output is e_z = z_r - z (eq. 7, 9). In kForceError u = f_e - f_d and Q's output is
  // eps_z = z_e - z (eq. 10, 13), so the position it asks for is z_e - eps_z.
  T base_m = z_d_m;
  T filter_input_N = f_measured_N;
  if (structure.mode == ForceControlMode::kForceError) {
    filter_input_N = f_measured_N - f_desired_N;
  } else if (structure.mode == ForceControlMode::kImpedanceReference) {
    base_m = c.assumed_ceiling_height_m + f_desired_N / c.k_eff_N_per_m;
  }
  AdmittanceMemory<T> filter = m.filter;
  T raw = -admittance_step(c.filter, filter, filter_input_N);
  if (structure.mode == ForceControlMode::kForceError &&
      structure.correction_sign == CorrectionSign::kLiteralEpsilon) {
    raw = -raw;
  }
  const T z_c_m = clamp_lanes(raw, c.correction_min_m, c.correction_max_m);
  // Lanes not engaged keep their filter at rest and their outputs as above.
  m.filter.y_m = select(m.engaged, filter.y_m, m.filter.y_m);
  m.filter.y_rate_m_s = select(m.engaged, filter.y_rate_m_s, m.filter.y_rate_m_s);
  out.z_c_m = select(m.engaged, z_c_m, out.z_c_m);
  out.z_cmd_m = select(m.engaged, T(base_m + z_c_m), out.z_cmd_m);
  return out;
}

class ForceController {
 public:
  ForceController() = default;
  /// dt_s: the control period; the filter is discretised for it once. `altitude` and
  /// `mass_kg`: the altitude PID's gains and the vehicle mass the controller assumes (kHybrid
  /// reads them).
  ForceController(const ForceControlParams& params, double dt_s, const PidGains& altitude = {},
                  double mass_kg = 1.0,
                  DerivativeSource derivative = DerivativeSource::kMeasurement);

  /// force_control_law on one lane. No allocation, no I/O.
  ForceControlOutput update(double t_s, double z_d_m, double f_measured_N, double f_desired_N,
                            double z_m = 0.0, double z_rate_m_s = 0.0) {
    return force_control_law(coefficients_, structure_, memory_, t_s, z_d_m, f_measured_N,
                             f_desired_N, z_m, z_rate_m_s);
  }
  void reset() { memory_ = {}; }

  bool engaged() const { return memory_.engaged; }
  const ForceControlCoefficients<double>& coefficients() const { return coefficients_; }
  ForceControlStructure structure() const { return structure_; }

 private:
  ForceControlStructure structure_;
  ForceControlCoefficients<double> coefficients_{};
  ForceControlMemory<double> memory_;
};

}  // namespace quadforce
