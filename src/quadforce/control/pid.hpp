// The PID law of eq. (3), (5), (6), one axis.
#pragma once

#include <algorithm>
#include <limits>

#include "quadforce/model/math.hpp"

namespace quadforce {

/// Where the derivative term takes its rate from.
enum class DerivativeSource {
  /// d/dt of the error, y_d_dot - y_dot, as eq. (5)-(6) read literally: the reference rate is
  /// the backward difference of the reference, so a reference step kicks for one period.
  kError,
  /// -y_dot only: reference changes do not enter the derivative term.
  kMeasurement,
};

/// Gains of one PID axis. Output units depend on the axis: m/s^2 for altitude (u_z),
/// N m for roll, pitch, yaw.
struct PidGains {
  double kp = 0.0;  ///< output per unit error
  double ki = 0.0;  ///< output per unit error integral (per unit error times s)
  double kd = 0.0;  ///< output per unit error rate (per unit error per s)
  /// Anti-windup: bound on |ki * integral of e| in output units; infinite = no bound.
  double integral_limit = std::numeric_limits<double>::infinity();
};

/// A PID's numbers, per lane (T = double or Lanes4): its gains and the bound on the integral.
template <class T>
struct PidCoefficients {
  T kp, ki, kd;
  /// |integral of e| <= integral_limit / |ki|; infinite without a limit or without ki.
  T integral_bound;
};

/// What changes a PID's law rather than its numbers (the same in every lane of a batch).
struct PidStructure {
  DerivativeSource derivative = DerivativeSource::kError;
  bool wrap_error_as_angle = false;
};

/// A PID's state between updates.
template <class T>
struct PidMemory {
  T integral{};
  T previous_reference{};
  /// Per lane: the lanes of a batch of episodes may restart one by one (engine/episode_batch.hpp).
  Mask<T> has_previous_reference{};
};

/// u = kp e + ki int(e) dt + kd e_dot, with e = y_d - y: one update of period dt_s (> 0).
/// `measurement_rate` is dy/dt from the sensor. Written once for one lane or several.
///
/// The integral uses the rectangle rule including the current error and is clamped so that
/// |ki * integral| <= integral_limit. On the first update after a reset the reference rate is
/// taken as zero, so that starting a run does not kick.
template <class T>
[[gnu::always_inline]] inline T pid_law(const PidCoefficients<T>& c, PidStructure structure,
                                        PidMemory<T>& m, const T& reference,
                                        const T& measurement, const T& measurement_rate,
                                        double dt_s) {
  T error = reference - measurement;
  // A yaw reference may run through several turns: act on the shortest angular distance.
  if (structure.wrap_error_as_angle) error = wrap_angle(error);

  // An infinite bound (no limit, or ki = 0) leaves the integral as it is.
  m.integral = clamp_lanes(T(m.integral + error * dt_s), T(-c.integral_bound), c.integral_bound);

  T reference_rate = broadcast<T>(0.0);
  if (structure.derivative == DerivativeSource::kError && any(m.has_previous_reference)) {
    reference_rate = select(m.has_previous_reference, T((reference - m.previous_reference) / dt_s),
                            reference_rate);
  }
  m.previous_reference = reference;
  m.has_previous_reference = m.has_previous_reference == m.has_previous_reference;  // all set
  const T error_rate = reference_rate - measurement_rate;

  return c.kp * error + c.ki * m.integral + c.kd * error_rate;
}

/// One PID axis (pid_law on one lane).
class Pid {
 public:
  Pid() = default;
  Pid(const PidGains& gains, DerivativeSource derivative, bool wrap_error_as_angle);

  /// One control update of period dt_s (> 0); see pid_law.
  double update(double reference, double measurement, double measurement_rate, double dt_s) {
    return pid_law(coefficients_, structure_, memory_, reference, measurement, measurement_rate,
                   dt_s);
  }
  void reset() { memory_ = {}; }

  double integral() const { return memory_.integral; }
  const PidCoefficients<double>& coefficients() const { return coefficients_; }
  PidStructure structure() const { return structure_; }

 private:
  PidCoefficients<double> coefficients_{0.0, 0.0, 0.0, std::numeric_limits<double>::infinity()};
  PidStructure structure_;
  PidMemory<double> memory_;
};

}  // namespace quadforce
