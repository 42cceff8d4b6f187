#include "quadforce/sim/scenario.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace quadforce {

bool exceeds_step_limit(double numerator, double denominator) {
  // Written so that a NaN ratio counts as exceeding: !(x <= limit).
  return !(numerator / denominator <= static_cast<double>(kMaxPhysicsSteps));
}

long long whole_ratio(double numerator, double denominator) {
  if (exceeds_step_limit(numerator, denominator)) return 0;  // checked before any cast
  const double ratio = numerator / denominator;
  const double rounded = std::round(ratio);
  if (!(rounded >= 1.0) || std::abs(ratio - rounded) > 1e-9 * rounded) return 0;
  return static_cast<long long>(rounded);  // in [1, 1e10]: exact, never out of range
}

namespace {

long long integer_ratio(double numerator, double denominator, const char* what) {
  if (exceeds_step_limit(numerator, denominator)) {
    throw std::invalid_argument(std::string(what) + " is more than " +
                                std::to_string(kMaxPhysicsSteps) + " physics steps");
  }
  const long long ratio = whole_ratio(numerator, denominator);
  if (ratio == 0) {
    throw std::invalid_argument(std::string(what) + " is not a positive integer multiple of " +
                                "the physics step");
  }
  return ratio;
}

}  // namespace

TickPlan tick_plan(const TimeSettings& time) {
  if (!(time.physics_dt_s >= kMinPhysicsDt_s && time.physics_dt_s <= kMaxPhysicsDt_s)) {
    throw std::invalid_argument("physics_dt must be in [1e-06, 1] s");
  }
  TickPlan plan;
  plan.physics_steps = integer_ratio(time.duration_s, time.physics_dt_s, "duration");
  plan.control_every = integer_ratio(time.control_dt_s, time.physics_dt_s, "control_dt");
  plan.output_every = integer_ratio(time.output_dt_s, time.physics_dt_s, "output.dt");
  return plan;
}

}  // namespace quadforce
