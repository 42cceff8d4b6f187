// The PID law of eq. (3), (5), (6), one axis.
#pragma once

#include <algorithm>
#include <limits>

#include "quadforce/core/math.hpp"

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

/// u = kp e + ki int(e) dt + kd e_dot, with e = y_d - y.
///
/// The integral uses the rectangle rule including the current error and is clamped so that
/// |ki * integral| <= integral_limit. On the first update after reset() the reference rate is
/// taken as zero, so that starting a run does not kick.
class Pid {
 public:
  Pid() = default;
  Pid(const PidGains& gains, DerivativeSource derivative, bool wrap_error_as_angle);

  /// One control update of period dt_s (> 0). `measurement_rate` is dy/dt from the sensor.
  /// Inline: four axes run every control period.
  double update(double reference, double measurement, double measurement_rate, double dt_s) {
    double error = reference - measurement;
    // A yaw reference may run through several turns: act on the shortest angular distance.
    if (wrap_error_as_angle_) error = wrap_angle(error);

    // An infinite bound (no limit, or ki = 0) leaves the integral as it is.
    integral_ = std::clamp(integral_ + error * dt_s, -integral_bound_, integral_bound_);

    double reference_rate = 0.0;
    if (derivative_ == DerivativeSource::kError && has_previous_reference_) {
      reference_rate = (reference - previous_reference_) / dt_s;
    }
    previous_reference_ = reference;
    has_previous_reference_ = true;
    const double error_rate = reference_rate - measurement_rate;

    return gains_.kp * error + gains_.ki * integral_ + gains_.kd * error_rate;
  }
  void reset();

  double integral() const { return integral_; }

 private:
  PidGains gains_;
  DerivativeSource derivative_ = DerivativeSource::kError;
  bool wrap_error_as_angle_ = false;
  /// |integral of e| <= integral_limit / |ki|; infinite without a limit or without ki.
  double integral_bound_ = std::numeric_limits<double>::infinity();
  double integral_ = 0.0;
  double previous_reference_ = 0.0;
  bool has_previous_reference_ = false;
};

}  // namespace quadforce
