#include "quadforce/core/pid.hpp"

#include <algorithm>
#include <cmath>

#include "quadforce/core/math.hpp"

namespace quadforce {

Pid::Pid(const PidGains& gains, DerivativeSource derivative, bool wrap_error_as_angle)
    : gains_(gains),
      derivative_(derivative),
      wrap_error_as_angle_(wrap_error_as_angle),
      integral_bound_(gains.ki != 0.0 && std::isfinite(gains.integral_limit)
                          ? gains.integral_limit / std::abs(gains.ki)
                          : std::numeric_limits<double>::infinity()) {}

void Pid::reset() {
  integral_ = 0.0;
  previous_reference_ = 0.0;
  has_previous_reference_ = false;
}

}  // namespace quadforce
