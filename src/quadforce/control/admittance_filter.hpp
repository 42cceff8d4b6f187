// The admittance filter Q(s) = 1 / (a s^2 + b s + k) of eq. (9) and (13), discretised exactly.
#pragma once

#include <Eigen/Core>

#include "quadforce/model/number.hpp"

namespace quadforce {

/// How the continuous filter becomes a difference equation.
enum class FilterDiscretisation {
  kExactZoh,      ///< Phi = e^{A T}: exact for an input held over each period (the default)
  kForwardEuler,  ///< Phi = I + A T: what a naive implementation does; for study only
};

struct AdmittanceParams {
  double a = 1.0;  ///< inertia-like coefficient (N s^2/m), > 0
  double b = 400.0;  ///< damping-like coefficient (N s/m), >= 0
  double k = 1.0;  ///< stiffness-like coefficient (N/m), >= 0
  FilterDiscretisation discretisation = FilterDiscretisation::kExactZoh;
};

/// The discrete filter's numbers per lane: x+ = Phi x + Gamma u.
template <class T>
struct AdmittanceCoefficients {
  T phi00, phi01, phi10, phi11;
  T gamma0, gamma1;
};

/// The filter's state x = [y (m), y_dot (m/s)].
template <class T>
struct AdmittanceMemory {
  T y_m{};
  T y_rate_m_s{};
};

/// One step x+ = Phi x + Gamma u with u (N) held; returns y (m). The operations and their order
/// of Eigen's Phi * x + Gamma * u, for one lane or several.
template <class T>
[[gnu::always_inline]] inline T admittance_step(const AdmittanceCoefficients<T>& c,
                                                AdmittanceMemory<T>& x, const T& input_N) {
  const T y = (c.phi00 * x.y_m + c.phi01 * x.y_rate_m_s) + c.gamma0 * input_N;
  const T y_rate = (c.phi10 * x.y_m + c.phi11 * x.y_rate_m_s) + c.gamma1 * input_N;
  x = {y, y_rate};
  return y;
}

/// y = Q(s) u with the input held over each period (zero-order hold).
///
/// State x = [y, y_dot] obeys x_dot = A x + B u, A = [0 1; -k/a -b/a], B = [0; 1/a]. The
/// discrete step x+ = Phi x + Gamma u uses Phi, Gamma from the matrix exponential of
/// [A B; 0 0] dt, so it equals the continuous response at the sample times for any period and
/// is stable whenever Q is (explicit Euler is not: with b/a = 400 it diverges above 5 ms).
/// kForwardEuler (Phi = I + A T, Gamma = B T) exists to reproduce that failure in studies.
/// The period is a constructor argument because Phi and Gamma are computed once for it.
class AdmittanceFilter {
 public:
  AdmittanceFilter() = default;
  AdmittanceFilter(const AdmittanceParams& params, double dt_s);

  /// Holds input u (N) for one period and returns the output y (m) at its end.
  double step(double input_N) { return admittance_step(coefficients_, x_, input_N); }
  void reset() { x_ = {}; }

  double output() const { return x_.y_m; }
  double dt() const { return dt_s_; }
  /// Phi and Gamma.
  const AdmittanceCoefficients<double>& coefficients() const { return coefficients_; }

 private:
  double dt_s_ = 0.0;
  AdmittanceCoefficients<double> coefficients_{1.0, 0.0, 0.0, 1.0, 0.0, 0.0};
  AdmittanceMemory<double> x_;
};

}  // namespace quadforce
