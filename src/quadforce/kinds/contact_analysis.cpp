#include "quadforce/kinds/contact_analysis.hpp"
#include "quadforce/sim/number_text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <unsupported/Eigen/MatrixFunctions>

namespace quadforce {

namespace {

using Row = Eigen::RowVectorXd;

/// Who a state belongs to: the plant evolves continuously; the controller's states are updated
/// by the sampled law (in the sampled model they read the plant's states held at the sample).
enum class Role { kPlant, kController };

/// A linear loop under construction: named states, then each state's rate as a row over the
/// states. The plant is driven by one held command u (the altitude loop's u_z, m/s^2), itself a
/// row over the states: x_dot = R x + b_u (U x), so A = R + b_u U. A reference step w (f_d or
/// z_d) enters as x_dot += b_w w, u += u_w w. The force f_e is a row too.
class LinearLoop {
 public:
  int add_state(std::string name, std::string unit, Role role) {
    names_.push_back(std::move(name));
    units_.push_back(std::move(unit));
    roles_.push_back(role);
    return static_cast<int>(names_.size()) - 1;
  }
  /// After the last add_state: the rows get their size.
  void sized() {
    const Eigen::Index n = size();
    rates_ = Eigen::MatrixXd::Zero(n, n);
    command_input = Eigen::VectorXd::Zero(n);
    command = Row::Zero(n);
    reference_rate = Eigen::VectorXd::Zero(n);
    force = Row::Zero(n);
  }
  Eigen::Index size() const { return static_cast<Eigen::Index>(names_.size()); }
  /// The state x_i as a row (a signal equal to it).
  Row x(int i) const { return Row::Unit(size(), i); }
  Row zero() const { return Row::Zero(size()); }
  /// dx_i/dt apart from the command (the state's own law).
  auto rate(int i) { return rates_.row(i); }

  Eigen::VectorXd command_input;  ///< b_u: d(x_dot)/du for the held command u
  Row command;                    ///< U: u = U x
  double command_reference = 0.0;  ///< u_w: du/dw
  Eigen::VectorXd reference_rate;  ///< d(x_dot)/dw other than through u
  Row force;                       ///< f_e = C x (N)

  Eigen::MatrixXd A() const { return rates_ + command_input * command; }
  Eigen::VectorXd reference_input() const {
    return reference_rate + command_input * command_reference;
  }

  /// The loop over one period T with the command computed from the states at the sample and
  /// held, and the controller's states integrating the plant's states as sampled: with
  /// x_k held, x_dot = A_own x + A_held x_k, so x_{k+1} = (E + G) x_k from
  /// exp([A_own A_held; 0 0] T) = [E G; 0 I].
  Eigen::MatrixXd sampled(double T) const {
    const Eigen::Index n = size();
    Eigen::MatrixXd own = Eigen::MatrixXd::Zero(n, n);
    Eigen::MatrixXd held = command_input * command;
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) {
        const bool read_held = roles_[static_cast<std::size_t>(i)] == Role::kController &&
                               roles_[static_cast<std::size_t>(j)] == Role::kPlant;
        (read_held ? held : own)(i, j) += rates_(i, j);
      }
    }
    Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    augmented.topLeftCorner(n, n) = own * T;
    augmented.topRightCorner(n, n) = held * T;
    const Eigen::MatrixXd e = augmented.exp();
    return e.topLeftCorner(n, n) + e.topRightCorner(n, n);
  }

  const std::vector<std::string>& names() const { return names_; }
  const std::vector<std::string>& units() const { return units_; }

 private:
  std::vector<std::string> names_, units_;
  std::vector<Role> roles_;
  Eigen::MatrixXd rates_;
};

/// The loop of docs/analysis.md, one block per part of the model. Deviations from the rest
/// state in contact: constants (g, z_e, z_d, f_d, the integral's rest value) drop out.
/// A new term of the controller is a state (if it has one) and a few lines in its block.
LinearLoop contact_loop(const ContactLoopParams& p) {
  const bool hybrid = p.mode == ForceControlMode::kHybrid;
  const bool filter = p.mode != ForceControlMode::kNone && !hybrid;
  const bool lag = p.motor_time_constant_s > 0.0;
  // Without k_i the integral feeds nothing back: a pole at 0 that no signal sees.
  const bool integral = p.altitude.ki != 0.0;

  LinearLoop L;
  const int z = L.add_state("z", "m", Role::kPlant);
  const int v = L.add_state("z_rate", "m/s", Role::kPlant);
  const int thrust = lag ? L.add_state("thrust_accel", "m/s^2", Role::kPlant) : -1;
  const int I = integral ? L.add_state("altitude_error_integral", "m s", Role::kController) : -1;
  const int y = filter ? L.add_state("filter_y", "m", Role::kController) : -1;
  const int y_rate = filter ? L.add_state("filter_y_rate", "m/s", Role::kController) : -1;
  const int residual = hybrid ? L.add_state("residual_z_c", "m", Role::kController) : -1;
  L.sized();

  // Contact (eq. 11 with damping), kept: f_e = k_e (z - z_e) + c_e z_dot.
  const Row f_e = p.stiffness_N_per_m * L.x(z) + p.damping_N_s_per_m * L.x(v);
  L.force = f_e;

  // The admittance filter y = Q(s) u, a y'' + b y' + k y = u, u = f_e (- f_d in force_error),
  // and the correction z_c = sigma y: sigma = -1 (z_c = Q (f_d - f_e), or -Q f_e), +1 for the
  // literal epsilon sign. z_cmd = z_d + z_c.
  Row z_cmd = L.zero(), z_cmd_rate = L.zero();
  if (filter) {
    const AdmittanceParams& q = p.filter;
    L.rate(y) = L.x(y_rate);
    L.rate(y_rate) = (f_e - q.k * L.x(y) - q.b * L.x(y_rate)) / q.a;
    const bool literal = p.mode == ForceControlMode::kForceError &&
                         p.correction_sign == CorrectionSign::kLiteralEpsilon;
    const double sigma = literal ? 1.0 : -1.0;
    z_cmd = sigma * L.x(y);
    z_cmd_rate = sigma * L.x(y_rate);
  }

  // kHybrid in contact, its ramp done and its estimate settled on k^ (docs/controllers.md):
  // z_cmd = z^_e + f_d / k^ + z_c, z_c' = (f_d - f_e) / ((tau - T_d) k_s), k_s = m^ k_p k^ / (m^ k_p + k^),
  // and the thrust gains f_d - c_v z' with c_v = max(0, 2 zeta sqrt(m^ (k^ + m^ k_p)) - m^ k_d).
  double hybrid_damping_N_s_per_m = 0.0;
  double hybrid_residual_gain = 0.0;  ///< 1 / ((tau - T_d) k_s), m/(N s)
  if (hybrid) {
    const double m_hat = p.controller_mass_kg;
    const double k_hat = p.estimated_stiffness_N_per_m;
    const double k_p = m_hat * p.altitude.kp;
    const double k_s = k_p * k_hat / (k_p + k_hat);
    hybrid_residual_gain =
        1.0 / ((p.hybrid.residual_time_constant_s -
                hybrid_derivative_lead_s(p.altitude, p.derivative)) * k_s);
    hybrid_damping_N_s_per_m = std::max(
        0.0, 2.0 * p.hybrid.damping_ratio * std::sqrt(m_hat * (k_hat + k_p)) - m_hat * p.altitude.kd);
    L.rate(residual) = -hybrid_residual_gain * f_e;
    z_cmd = L.x(residual);
    z_cmd_rate = -hybrid_residual_gain * f_e;
  }

  // The altitude PID (eq. 5): u_z = k_p e + k_i int e + k_d e_rate, e = z_cmd - z; the rate of
  // the error (reference rate included, kError) or of the measurement only (kMeasurement).
  const Row error = z_cmd - L.x(z);
  const Row error_rate =
      (p.derivative == DerivativeSource::kError ? z_cmd_rate : L.zero()) - L.x(v);
  L.command = p.altitude.kp * error + p.altitude.kd * error_rate;
  if (integral) {
    L.rate(I) = error;
    L.command += p.altitude.ki * L.x(I);
  }

  if (hybrid) {  // the feed-forward's damping, as a command (m/s^2 of m^)
    L.command += -(hybrid_damping_N_s_per_m / p.controller_mass_kg) * L.x(v);
  }

  // Vertical dynamics at small tilt: m z'' = u_T - m g - f_e with u_T = m^ (u_z + g) (eq. 4),
  // through the rotors' lag if any: thrust_accel = (u_T - u_T,rest) / m, tau F' = F_cmd - F.
  const double thrust_per_command = p.controller_mass_kg / p.mass_kg;
  L.rate(z) = L.x(v);
  if (lag) {
    L.rate(v) = L.x(thrust) - f_e / p.mass_kg;
    L.rate(thrust) = -L.x(thrust) / p.motor_time_constant_s;
    L.command_input(thrust) = thrust_per_command / p.motor_time_constant_s;
  } else {
    L.rate(v) = -f_e / p.mass_kg;
    L.command_input(v) = thrust_per_command;
  }

  // The reference step whose force response ranks the poles: f_d (the filter's input falls by
  // it) in force_error; z_d (the PID's error rises by it) otherwise.
  if (p.mode == ForceControlMode::kForceError) {
    L.reference_rate(y_rate) = -1.0 / p.filter.a;
  } else if (hybrid) {
    // f_d enters the feed-forward (1/m^ in command units), the reference (k_p / k^, and k_d
    // times its rate, which a step makes an impulse: left out), the residual integral and,
    // through the error, the PID's integral.
    const double k_hat = p.estimated_stiffness_N_per_m;
    L.command_reference = 1.0 / p.controller_mass_kg + p.altitude.kp / k_hat;
    L.reference_rate(residual) = hybrid_residual_gain;
    if (integral) L.reference_rate(I) = 1.0 / k_hat;
  } else {
    L.command_reference = p.altitude.kp;
    if (integral) L.reference_rate(I) = 1.0;
  }
  return L;
}

/// cond_2 of the columns of V (each of unit norm, as Eigen's eigenvectors are): infinite when V
/// is singular to working precision (a defective matrix).
double condition_number(const Eigen::MatrixXcd& V) {
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(V);
  const Eigen::VectorXd sigma = svd.singularValues();
  if (sigma.size() == 0) return 1.0;
  const double smallest = sigma(sigma.size() - 1);
  if (!(smallest > std::numeric_limits<double>::epsilon() * sigma(0))) {
    return std::numeric_limits<double>::infinity();
  }
  return sigma(0) / smallest;
}

Stability worst(Stability a, Stability b) { return static_cast<int>(a) > static_cast<int>(b) ? a : b; }

/// The verdict on a signed distance from the stability boundary (< 0 inside) with `tolerance`.
Stability verdict(double distance, double tolerance) {
  if (distance < -tolerance) return Stability::kStable;
  if (distance > tolerance) return Stability::kUnstable;
  return Stability::kMarginal;
}

std::string scientific(double x) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, x, std::chars_format::scientific, 3);
  return ec == std::errc() ? std::string(buffer, end) : std::string("?");
}

/// Eigenvalues so sensitive that a pole may move by more than this share of ||M|| are not
/// trusted (a warning).
constexpr double kTrustedRelativeError = 1e-6;

/// The tolerance of the eigenvalues of a matrix (its order `n`, Frobenius norm `norm_F`,
/// eigenvector condition `condition`, `extra` backward error), and whether to warn: a
/// defective matrix (a Jordan block, condition infinite) moves its eigenvalues by about
/// sqrt(eps ||M||) per rounding of ||M||, which is then the tolerance; an ill-conditioned one
/// by more than kTrustedRelativeError of ||M||.
struct PoleTolerance {
  double tolerance = 0.0;
  bool defective = false;
  bool untrusted = false;  ///< defective, or ill-conditioned
};
PoleTolerance pole_tolerance(double condition, Eigen::Index n, double norm_F, double extra = 0.0);

}  // namespace

const char* stability_name(Stability stability) {
  switch (stability) {
    case Stability::kStable: return "stable";
    case Stability::kMarginal: return "marginal";
    case Stability::kUnstable: return "unstable";
  }
  return "?";
}

double eigenvalue_tolerance(double eigenvector_condition, Eigen::Index n, double norm_F,
                            double extra) {
  const double backward =
      static_cast<double>(n) * std::numeric_limits<double>::epsilon() * norm_F + extra;
  return eigenvector_condition * backward;
}

namespace {

PoleTolerance pole_tolerance(double condition, Eigen::Index n, double norm_F, double extra) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  PoleTolerance t;
  t.defective = !std::isfinite(condition);
  t.tolerance = t.defective ? std::sqrt(eps) * std::max(norm_F, 1.0)
                            : eigenvalue_tolerance(condition, n, norm_F, extra);
  t.untrusted = t.defective || condition * static_cast<double>(n) * eps > kTrustedRelativeError;
  return t;
}

}  // namespace

const char* mode_name(ForceControlMode mode) {
  switch (mode) {
    case ForceControlMode::kNone: return "none";
    case ForceControlMode::kForce: return "force";
    case ForceControlMode::kForceError: return "force_error";
    case ForceControlMode::kImpedanceReference: return "impedance_reference";
    case ForceControlMode::kHybrid: return "hybrid";
  }
  return "?";
}

ContactLoopParams contact_loop_params(const Scenario& s) {
  if (s.controller_kind != "paper") {
    throw std::invalid_argument("controller.kind: the contact analysis models the built-in "
                                "`paper` controller, got '" + s.controller_kind + "'");
  }
  const SurfaceParams& surface = s.plant.surface;
  if (!(surface.normal_W.x() == 0.0 && surface.normal_W.y() == 0.0 &&
        surface.normal_W.z() == -1.0)) {
    throw std::invalid_argument(
        "environment.surface.normal: the contact analysis is of a ceiling, normal [0, 0, -1] "
        "(the vertical loop); got [" + number_text(surface.normal_W.x()) + ", " +
        number_text(surface.normal_W.y()) + ", " + number_text(surface.normal_W.z()) + "]");
  }
  if (surface.normal_law != NormalLaw::kLinear) {
    // Its stiffness at the operating point, n k d^(n-1), would need the equilibrium depth
    // first; the analysis is of the linear law only.
    throw std::invalid_argument("environment.surface.normal_law: the contact analysis is of the "
                                "linear law (a spring k_e and a damper c_e); got hunt_crossley");
  }
  if (!(surface.stiffness_N_per_m > 0.0)) {
    throw std::invalid_argument("environment.surface.stiffness: the contact analysis needs a "
                                "surface that pushes (k_e > 0 N/m), got " +
                                number_text(surface.stiffness_N_per_m));
  }
  ContactLoopParams p;
  p.mass_kg = s.plant.vehicle.mass_kg;
  p.controller_mass_kg = s.plant.vehicle.mass_kg;  // the paper's exact model (paper_controller_params)
  p.altitude = s.gains.altitude;
  p.derivative = s.gains.derivative;
  p.motor_time_constant_s = s.plant.vehicle.rotor.time_constant_s;
  p.stiffness_N_per_m = surface.stiffness_N_per_m;
  p.damping_N_s_per_m = surface.damping_N_s_per_m;
  p.mode = s.force_control.mode;
  p.correction_sign = s.force_control.correction_sign;
  p.filter = s.force_control.filter;
  p.control_dt_s = s.time.control_dt_s;
  p.hybrid = s.force_control.hybrid;
  p.estimated_stiffness_N_per_m = s.force_control.hybrid.estimate_stiffness
                                      ? surface.stiffness_N_per_m
                                      : s.force_control.assumed_stiffness_N_per_m;
  return p;
}

ContactAnalysis analyze_contact(const ContactLoopParams& params) {
  if (!(params.mass_kg > 0.0) || !(params.controller_mass_kg > 0.0)) {
    throw std::invalid_argument("contact analysis: the masses must be > 0 kg");
  }
  if (params.mode != ForceControlMode::kNone && params.mode != ForceControlMode::kHybrid &&
      !(params.filter.a > 0.0)) {
    throw std::invalid_argument("force_control.filter.a: must be > 0 N s^2/m, got " +
                                number_text(params.filter.a) + " (mode " +
                                mode_name(params.mode) + ")");
  }
  if (!(params.control_dt_s > 0.0)) {
    throw std::invalid_argument("control_dt: must be > 0 s");
  }
  const LinearLoop loop = contact_loop(params);
  ContactAnalysis out;
  out.params = params;
  out.state_names = loop.names();
  out.state_units = loop.units();
  out.A = loop.A();

  const Eigen::EigenSolver<Eigen::MatrixXd> eigen(out.A, true);
  if (eigen.info() != Eigen::Success) {
    throw std::runtime_error("contact analysis: the eigenvalues of A did not converge");
  }
  const Eigen::VectorXcd lambda = eigen.eigenvalues();
  const Eigen::MatrixXcd V = eigen.eigenvectors();
  // Modal amplitudes of the force's step response: f(t) - f(inf) = sum c_i e^{s_i t} with
  // c_i = (C v_i) (w_i b) / s_i, w_i the rows of V^-1. A defective A (repeated poles without
  // a full set of eigenvectors) has no such sum: the weights then stay 0.
  std::vector<double> weights(static_cast<std::size_t>(lambda.size()), 0.0);
  std::vector<double> amplitudes(weights.size(), 0.0);
  const Eigen::FullPivLU<Eigen::MatrixXcd> lu(V);
  if (lu.isInvertible() && lu.rcond() > 1e-12) {
    const Eigen::MatrixXcd W = lu.inverse();
    const Eigen::VectorXcd b = loop.reference_input().cast<std::complex<double>>();
    const Eigen::RowVectorXcd C = loop.force.cast<std::complex<double>>();
    for (Eigen::Index i = 0; i < lambda.size(); ++i) {
      const std::complex<double> c = (C * V.col(i))(0) * (W.row(i) * b)(0) / lambda(i);
      const double re = std::abs(lambda(i).real());
      amplitudes[static_cast<std::size_t>(i)] = std::abs(c);
      weights[static_cast<std::size_t>(i)] =
          re > 0.0 ? std::abs(c) / re : std::numeric_limits<double>::infinity();
    }
  }
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    ContactPole pole;
    pole.s = lambda(i);
    const double re = std::abs(pole.s.real());
    pole.time_constant_s = re > 0.0 ? 1.0 / re : std::numeric_limits<double>::infinity();
    pole.natural_frequency_rad_s = std::abs(pole.s);
    // A pair: its imaginary part is more than rounding of its size.
    if (std::abs(pole.s.imag()) > 1e-12 * std::max(1.0, pole.natural_frequency_rad_s)) {
      pole.damping_ratio = -pole.s.real() / pole.natural_frequency_rad_s;
    } else {
      pole.s = {pole.s.real(), 0.0};
    }
    pole.force_weight_s = weights[static_cast<std::size_t>(i)];
    pole.force_amplitude = amplitudes[static_cast<std::size_t>(i)];
    out.poles.push_back(pole);
  }
  std::sort(out.poles.begin(), out.poles.end(), [](const ContactPole& a, const ContactPole& b) {
    if (a.s.real() != b.s.real()) return a.s.real() > b.s.real();
    return a.s.imag() > b.s.imag();
  });
  out.slowest = 0;
  out.force_dominant = 0;
  // The slowest pole that carries at least kSettlingBand of the force's response: a mode with
  // less cannot hold the force outside a band that wide for long (a slow mode of the integrals
  // can weigh much in time, |c| / |Re s|, and little in force). Slowest first, so a pair's
  // first pole (Im > 0) is the one kept.
  double largest = 0.0;
  for (const ContactPole& pole : out.poles) largest = std::max(largest, pole.force_amplitude);
  for (std::size_t i = 0; i < out.poles.size(); ++i) {
    if (out.poles[i].force_amplitude >= kSettlingBand * largest) {
      out.force_dominant = i;
      break;
    }
  }
  out.force_time_constant_s = out.poles[out.force_dominant].time_constant_s;

  // Stability with the tolerance the numerics give (docs/analysis.md#numerics): a pole whose
  // real part is within it of 0 is marginal, neither stable nor unstable.
  const double norm_A = out.A.norm();
  out.eigenvector_condition = condition_number(V);
  const PoleTolerance tol = pole_tolerance(out.eigenvector_condition, out.A.rows(), norm_A);
  out.stability_tolerance_per_s = tol.tolerance;
  if (tol.defective) {
    out.warnings.push_back(
        "the state matrix A is defective (repeated poles without independent eigenvectors): "
        "its poles are known only to about sqrt(eps) ||A|| = " +
        scientific(out.stability_tolerance_per_s) + " 1/s, and the force weights are not computed");
  } else if (tol.untrusted) {
    out.warnings.push_back("the eigenvectors of A are ill-conditioned (cond = " +
                           scientific(out.eigenvector_condition) +
                           "): a pole may be off by up to " +
                           scientific(out.stability_tolerance_per_s) + " 1/s (||A||_F = " +
                           scientific(norm_A) + ")");
  }
  out.stability = Stability::kStable;
  for (const ContactPole& pole : out.poles) {
    const Stability v = verdict(pole.s.real(), out.stability_tolerance_per_s);
    if (v == Stability::kMarginal) {
      out.warnings.push_back("the pole " + scientific(pole.s.real()) +
                             (pole.s.imag() != 0.0 ? (pole.s.imag() < 0.0 ? " - " : " + ") +
                                                          scientific(std::abs(pole.s.imag())) + "i"
                                                    : std::string()) +
                             " 1/s is within the tolerance " +
                             scientific(out.stability_tolerance_per_s) +
                             " 1/s of the imaginary axis: marginal, its sign is rounding");
    }
    out.stability = worst(out.stability, v);
  }
  out.stable = out.stability == Stability::kStable;

  const Eigen::MatrixXd Phi = loop.sampled(params.control_dt_s);
  const Eigen::EigenSolver<Eigen::MatrixXd> sampled(Phi, false);
  if (sampled.info() != Eigen::Success) {
    throw std::runtime_error("contact analysis: the eigenvalues of the sampled loop did not "
                             "converge");
  }
  for (Eigen::Index i = 0; i < sampled.eigenvalues().size(); ++i) {
    out.sampled_poles.push_back(sampled.eigenvalues()(i));
    out.sampled_spectral_radius =
        std::max(out.sampled_spectral_radius, std::abs(sampled.eigenvalues()(i)));
  }
  {
    // The exponential's own error, about eps ||A T|| relative (scaling and squaring), is added
    // to the eigenvalue solver's backward error.
    // The eigenvectors from a solver of their own: computing them changes the Schur steps and
    // so the last digits of the eigenvalues, which stay those of the eigenvalues-only solver.
    const Eigen::EigenSolver<Eigen::MatrixXd> vectors(Phi, true);
    const double condition = vectors.info() == Eigen::Success
                                 ? condition_number(vectors.eigenvectors())
                                 : std::numeric_limits<double>::infinity();
    const double exp_error = std::numeric_limits<double>::epsilon() * norm_A *
                             params.control_dt_s * Phi.norm();
    const PoleTolerance sampled_tol = pole_tolerance(condition, Phi.rows(), Phi.norm(), exp_error);
    out.sampled_tolerance = sampled_tol.tolerance;
    if (sampled_tol.untrusted) {
      out.warnings.push_back("the sampled loop's eigenvectors are ill-conditioned (cond = " +
                             scientific(condition) + "): its spectral radius may be off by up "
                             "to " + scientific(out.sampled_tolerance));
    }
  }
  std::sort(out.sampled_poles.begin(), out.sampled_poles.end(),
            [](const std::complex<double>& a, const std::complex<double>& b) {
              if (std::abs(a) != std::abs(b)) return std::abs(a) > std::abs(b);
              return a.imag() > b.imag();
            });
  out.sampled_stability = verdict(out.sampled_spectral_radius - 1.0, out.sampled_tolerance);
  if (out.sampled_stability == Stability::kMarginal) {
    out.warnings.push_back("the sampled loop's spectral radius " +
                           scientific(out.sampled_spectral_radius) + " is within the tolerance " +
                           scientific(out.sampled_tolerance) + " of 1: marginal");
  }
  out.sampled_stable = out.sampled_stability == Stability::kStable;
  return out;
}

ContactAnalysis analyze_contact(const Scenario& scenario) {
  return analyze_contact(contact_loop_params(scenario));
}

}  // namespace quadforce
