// The reference schedules of a run, evaluated at the control updates: what the pipeline hands
// every controller (ControllerInput's references).
#pragma once

#include <array>
#include <cstddef>
#include <limits>

#include "quadforce/control/flight_controller.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce {

/// Evaluates all reference schedules at t.
FlightReference scheduled_reference(const References& references, double t_s);

/// All reference schedules at one time.
struct ReferencesAt {
  FlightReference flight;
  double force_N = 0.0;
};

/// Evaluates the reference schedules at control times that mostly grow, each in O(1)
/// (Schedule::at), and each only when the value it last gave has stopped holding; a schedule
/// in a ramp follows the ramp's formula until the ramp ends. The same values as
/// scheduled_reference and references.force_N(t).
class ReferenceTracker {
 public:
  explicit ReferenceTracker(const References& references) : references_(&references) {}
  void reset() {
    held_ = {};
    ramp_count_ = 0;
    all_from_s_ = kNever;
    all_until_s_ = -kNever;
  }
  /// The references at t_s. Inline: while every schedule holds or ramps, it is two comparisons
  /// and the ramps' values.
  const ReferencesAt& at(double t_s) {
    if (!(t_s >= all_from_s_ && t_s < all_until_s_)) {
      refresh(t_s);
    } else {
      for (std::size_t i = 0; i < ramp_count_; ++i) {
        value(ramping_[i]) = held_[ramping_[i]].ramp.value_at(t_s);
      }
    }
    return current_;
  }

 private:
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  static constexpr std::size_t kSchedules = 5;  ///< z, roll, pitch, yaw, force
  /// What one schedule last gave holds, or follows `ramp`, over [from_s, until_s).
  struct Held {
    std::size_t passed = 0;  ///< Schedule::at's count of changes over
    double from_s = kNever;
    double until_s = -kNever;
    bool ramping = false;
    Schedule::Ramp ramp;  ///< while ramping
  };
  /// Evaluates the schedules whose values no longer hold at t_s.
  void refresh(double t_s);
  /// Schedule i's current value, and the schedule, in held_'s order.
  double& value(std::size_t schedule) {
    switch (schedule) {
      case 0: return current_.flight.z_m;
      case 1: return current_.flight.roll_rad;
      case 2: return current_.flight.pitch_rad;
      case 3: return current_.flight.yaw_rad;
      default: return current_.force_N;
    }
  }
  const Schedule& schedule(std::size_t i) const {
    switch (i) {
      case 0: return references_->z_m;
      case 1: return references_->roll_rad;
      case 2: return references_->pitch_rad;
      case 3: return references_->yaw_rad;
      default: return references_->force_N;
    }
  }

  const References* references_;  ///< not owned: the scenario's, which outlives the tracker
  std::array<Held, kSchedules> held_{};
  std::array<std::size_t, kSchedules> ramping_{};  ///< the schedules that ramp, first ramp_count_
  std::size_t ramp_count_ = 0;
  ReferencesAt current_;
  double all_from_s_ = kNever;  ///< every value holds or ramps over [all_from_s_, all_until_s_)
  double all_until_s_ = -kNever;
};

}  // namespace quadforce
