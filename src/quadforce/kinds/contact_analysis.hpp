// The linearised closed loop of the altitude/force loop in contact with a ceiling: its state
// matrix, poles, the force time constant, damping and stability (docs/analysis.md). Eigen only.
#pragma once

#include <complex>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "quadforce/control/admittance_filter.hpp"
#include "quadforce/control/force_controller.hpp"
#include "quadforce/control/pid.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce {

/// The numbers the linear model reads, taken from a scenario (contact_loop_params).
struct ContactLoopParams {
  double mass_kg = 1.0;             ///< m, the plant's mass
  double controller_mass_kg = 1.0;  ///< m^ of eq. (4): the controller's thrust is m^ (u_z + g)
  PidGains altitude;                ///< u_z (m/s^2) per m of altitude error, eq. (5)
  DerivativeSource derivative = DerivativeSource::kError;
  double motor_time_constant_s = 0.0;  ///< first-order rotor lag; 0: thrust follows at once
  double stiffness_N_per_m = 1000.0;   ///< k_e
  double damping_N_s_per_m = 0.0;      ///< c_e
  ForceControlMode mode = ForceControlMode::kNone;
  CorrectionSign correction_sign = CorrectionSign::kRaiseOnDeficit;
  AdmittanceParams filter;  ///< Q(s) = 1 / (a s^2 + b s + k)
  double control_dt_s = 0.001;  ///< the sampling period of the control law (s)
  /// kHybrid: its parameters, and the stiffness its estimate k^ has settled on (N/m): k_e with
  /// `stiffness: online` (the estimate is exact for a spring), else the assumed stiffness.
  HybridForceParams hybrid;
  double estimated_stiffness_N_per_m = 1000.0;
};

/// The YAML name of a force-control mode (force_control.mode).
const char* mode_name(ForceControlMode mode);

/// The parameters of `scenario`'s loop. Throws std::invalid_argument, naming the key, when the
/// model does not apply: a controller kind other than `paper`, a surface that is not a ceiling
/// (environment.surface.normal [0, 0, -1]) or without stiffness.
ContactLoopParams contact_loop_params(const Scenario& scenario);

/// The share of the force's step response below which a pole is not the one that decides the
/// force's settling (the default metrics.force_band).
inline constexpr double kSettlingBand = 0.05;

/// The verdict on a pole, or on the loop (its worst pole): within the tolerance of the
/// stability boundary (Re s = 0, or |z| = 1 sampled) it is marginal, whatever its sign.
enum class Stability { kStable, kMarginal, kUnstable };
const char* stability_name(Stability stability);

/// The error bound a computed eigenvalue of `M` carries: cond(V) n eps ||M||_F (Bauer-Fike with
/// the QR algorithm's backward error n eps ||M||_F; V the unit eigenvectors, cond its 2-norm
/// condition number), and `extra` added to the backward error. Infinite when V is singular.
double eigenvalue_tolerance(double eigenvector_condition, Eigen::Index n, double norm_F,
                            double extra = 0.0);

/// One closed-loop pole.
struct ContactPole {
  std::complex<double> s;           ///< the eigenvalue of A (1/s)
  double time_constant_s = 0.0;     ///< 1 / |Re s| (infinite on the imaginary axis)
  double natural_frequency_rad_s = 0.0;  ///< |s|
  std::optional<double> damping_ratio;   ///< -Re s / |s| for a complex pole; none for a real one
  /// How much of the contact force's step response the pole carries: |c_i / Re s_i| (N s per N
  /// of step), c_i its modal amplitude in f_e(t) - f_e(inf) = sum c_i e^{s_i t}, for a step of
  /// f_d (mode force_error) or of the altitude reference z_d (other modes).
  double force_weight_s = 0.0;
  /// |c_i|: the pole's share of that response at t = 0 (N per unit of the step).
  double force_amplitude = 0.0;
};

/// The analysis of one loop.
struct ContactAnalysis {
  ContactLoopParams params;
  std::vector<std::string> state_names;  ///< the state vector, in A's order
  std::vector<std::string> state_units;
  Eigen::MatrixXd A;                     ///< x_dot = A x (continuous; deviations from the rest)
  std::vector<ContactPole> poles;        ///< slowest first (largest real part first)
  std::size_t slowest = 0;               ///< index in poles of the pole with the largest Re
  /// The slowest pole whose force_amplitude is at least kSettlingBand of the largest.
  std::size_t force_dominant = 0;
  double force_time_constant_s = 0.0;    ///< 1 / |Re| of the force-dominant pole
  /// The loop's verdict: every Re s < -stability_tolerance_per_s (stable), one above
  /// +tolerance (unstable), else marginal: a pole the numerics cannot place on either side.
  Stability stability = Stability::kUnstable;
  bool stable = false;                   ///< stability == kStable
  /// eigenvalue_tolerance of A (1/s): how far a computed pole may be from the exact one.
  double stability_tolerance_per_s = 0.0;
  double eigenvector_condition = 0.0;    ///< cond_2 of A's unit eigenvectors (infinite: defective)
  /// Why the poles (or the sampled poles) cannot be trusted, if so: eigenvectors so badly
  /// conditioned that a pole may move by more than 1e-6 of ||A|| (or A is defective), or a
  /// pole the tolerance calls marginal. Empty when the numbers are sound.
  std::vector<std::string> warnings;
  /// The loop sampled at control_dt (the control law's inputs and output held over each
  /// period, the plant continuous): the eigenvalues of the one-period map.
  std::vector<std::complex<double>> sampled_poles;
  double sampled_spectral_radius = 0.0;  ///< max |z|
  /// max |z| < 1 - sampled_tolerance (stable), > 1 + it (unstable), else marginal.
  Stability sampled_stability = Stability::kUnstable;
  bool sampled_stable = false;           ///< sampled_stability == kStable
  /// eigenvalue_tolerance of the one-period map, its matrix exponential's error included.
  double sampled_tolerance = 0.0;
};

/// The linearised loop of `params` (docs/analysis.md): A, its poles and what they say.
ContactAnalysis analyze_contact(const ContactLoopParams& params);

/// analyze_contact(contact_loop_params(scenario)).
ContactAnalysis analyze_contact(const Scenario& scenario);

}  // namespace quadforce
