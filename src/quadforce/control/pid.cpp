#include "quadforce/control/pid.hpp"

#include <cmath>

namespace quadforce {

Pid::Pid(const PidGains& gains, DerivativeSource derivative, bool wrap_error_as_angle)
    : coefficients_{gains.kp, gains.ki, gains.kd,
                    gains.ki != 0.0 && std::isfinite(gains.integral_limit)
                        ? gains.integral_limit / std::abs(gains.ki)
                        : std::numeric_limits<double>::infinity()},
      structure_{derivative, wrap_error_as_angle} {}

}  // namespace quadforce
