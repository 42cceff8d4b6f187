// The reference schedules of a run, evaluated at the control updates: what the pipeline hands
// every controller (ControllerInput's references).
#pragma once

#include <array>
#include <cstddef>
#include <limits>

#include "quadforce/control/controller.hpp"
#include "quadforce/control/flight_controller.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce {

/// The references of one control update, per lane (L = double, or lanes): the schedules of
/// References at one time, as a control policy is given them (it may change them: a force
/// set-point replaces force_N).
template <class L>
struct ReferenceSignals {
  L z_m{}, roll_rad{}, pitch_rad{}, yaw_rad{};  ///< altitude (m, world z) and attitude (rad)
  L force_N{};   ///< desired contact force f_d (N, compressive positive)
  L x_m{}, y_m{};  ///< horizontal position in W (m)
};

/// All reference schedules at one time.
using ReferencesAt = ReferenceSignals<double>;

/// Evaluates all reference schedules at t.
ReferencesAt scheduled_reference(const References& references, double t_s);

/// The references of r as the controller input's.
inline void set_references(const ReferenceSignals<double>& r, ControllerInput& in) {
  in.z_ref_m = r.z_m;
  in.roll_ref_rad = r.roll_rad;
  in.pitch_ref_rad = r.pitch_rad;
  in.yaw_ref_rad = r.yaw_rad;
  in.f_desired_N = r.force_N;
  in.x_ref_m = r.x_m;
  in.y_ref_m = r.y_m;
}

/// The references of a controller input.
inline ReferenceSignals<double> references_of(const ControllerInput& in) {
  return {in.z_ref_m, in.roll_ref_rad, in.pitch_ref_rad, in.yaw_ref_rad,
          in.f_desired_N, in.x_ref_m, in.y_ref_m};
}

/// Evaluates the reference schedules at control times that mostly grow, each in O(1)
/// (Schedule::at), and each only when the value it last gave has stopped holding; a schedule
/// in a ramp follows the ramp's formula until the ramp ends. The same values as
/// scheduled_reference.
class ReferenceTracker {
 public:
  explicit ReferenceTracker(const References& references) : references_(&references) {}
  void reset() {
    moved_ = true;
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
      moved_ = true;
    } else {
      for (std::size_t i = 0; i < ramp_count_; ++i) {
        value(ramping_[i]) = held_[ramping_[i]].ramp.value_at(t_s);
      }
      moved_ = moved_ || ramp_count_ > 0;
    }
    return current_;
  }
  /// Whether a value may have changed since the last take_moved() (false: every at() since then
  /// gave the same numbers), so that a copy of them may be kept; and it starts over. True after
  /// reset.
  bool take_moved() {
    const bool moved = moved_;
    moved_ = false;
    return moved;
  }
  /// The next take_moved() gives true: for a holder whose copy of the values was set back.
  void mark_moved() { moved_ = true; }

 private:
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  static constexpr std::size_t kSchedules = 7;  ///< z, roll, pitch, yaw, force, x, y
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
      case 0: return current_.z_m;
      case 1: return current_.roll_rad;
      case 2: return current_.pitch_rad;
      case 3: return current_.yaw_rad;
      case 4: return current_.force_N;
      case 5: return current_.x_m;
      default: return current_.y_m;
    }
  }
  const Schedule& schedule(std::size_t i) const {
    switch (i) {
      case 0: return references_->z_m;
      case 1: return references_->roll_rad;
      case 2: return references_->pitch_rad;
      case 3: return references_->yaw_rad;
      case 4: return references_->force_N;
      case 5: return references_->x_m;
      default: return references_->y_m;
    }
  }

  const References* references_;  ///< not owned: the scenario's, which outlives the tracker
  std::array<Held, kSchedules> held_{};
  std::array<std::size_t, kSchedules> ramping_{};  ///< the schedules that ramp, first ramp_count_
  std::size_t ramp_count_ = 0;
  ReferencesAt current_;
  double all_from_s_ = kNever;  ///< every value holds or ramps over [all_from_s_, all_until_s_)
  double all_until_s_ = -kNever;
  bool moved_ = true;
};

}  // namespace quadforce
