// The position-based force control outer loop of section 3 (eq. 7-13): an admittance filter
// turns the measured contact force into a correction of the altitude reference.
#pragma once

#include <limits>

#include "quadforce/control/admittance_filter.hpp"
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
};

/// A force loop's output per lane.
template <class T>
struct BasicForceControlOutput {
  T z_c_m{};    ///< correction (m): filter output after the bounds
  T z_cmd_m{};  ///< reference the altitude loop tracks (m)
  Mask<T> engaged{};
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
};

template <class T>
struct ForceControlMemory {
  AdmittanceMemory<T> filter;  ///< at rest until engaged
  Mask<T> engaged{};
};

/// One control update of the outer loop at time t_s with scheduled altitude z_d (m), measured
/// force f_e (N, compressive positive) and desired force f_d (N). Written once for one lane or
/// several; a lane not yet engaged gives z_c = 0, z_cmd = z_d and leaves its filter at rest.
template <class T>
[[gnu::always_inline]] inline BasicForceControlOutput<T> force_control_law(
    const ForceControlCoefficients<T>& c, ForceControlStructure structure,
    ForceControlMemory<T>& m, double t_s, const T& z_d_m, const T& f_measured_N,
    const T& f_desired_N) {
  BasicForceControlOutput<T> out;
  out.z_cmd_m = z_d_m;
  if (structure.mode == ForceControlMode::kNone) return out;

  if (!all(m.engaged)) {  // engagement latches
    switch (structure.engage) {
      case EngageMode::kOnContact: m.engaged |= f_measured_N > c.engage_threshold_N; break;
      case EngageMode::kAtTime: m.engaged |= broadcast<T>(t_s) >= c.engage_time_s; break;
      case EngageMode::kAlways: m.engaged = m.engaged == m.engaged; break;
    }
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
  /// dt_s: the control period; the filter is discretised for it once.
  ForceController(const ForceControlParams& params, double dt_s);

  /// force_control_law on one lane. No allocation, no I/O.
  ForceControlOutput update(double t_s, double z_d_m, double f_measured_N, double f_desired_N) {
    return force_control_law(coefficients_, structure_, memory_, t_s, z_d_m, f_measured_N,
                             f_desired_N);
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
