// Piecewise reference signals: an initial value, then steps and ramps at given times.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

namespace quadforce {

/// One change of a schedule: from `time_s` the value moves to `value`, linearly over
/// `ramp_duration_s` (0 = a step at `time_s`).
struct ScheduleChange {
  double time_s = 0.0;
  double value = 0.0;
  double ramp_duration_s = 0.0;
};

/// A reference r(t). Changes are ordered in time and do not overlap (each ramp ends before the
/// next change starts); Schedule's constructor checks that.
class Schedule {
 public:
  Schedule() = default;
  explicit Schedule(double initial_value, std::vector<ScheduleChange> changes = {});

  /// r(t); allocation-free, O(number of changes).
  double operator()(double t_s) const;

  /// Whether r(t) differs from the constant 0 (the schedule of an absent key).
  bool is_set() const { return initial_ != 0.0 || !changes_.empty(); }

  /// r(t) for callers whose t mostly grows (a control loop): `passed` counts the changes known
  /// to be over at t, and the search starts after them; it is updated, and reset when t has
  /// gone back. Start it at 0. The same value as operator(), in O(1) per call in time order.
  /// Inline: its usual case, between changes, costs a few comparisons.
  double at(double t_s, std::size_t& passed) const {
    const std::size_t n = changes_.size();
    if (passed <= n && (passed == 0 || t_s >= end_of(passed - 1))) {
      const double held = passed == 0 ? initial_ : changes_[passed - 1].value;
      if (passed == n || t_s < changes_[passed].time_s) return held;
      if (t_s < end_of(passed)) return Ramp(held, changes_[passed]).value_at(t_s);
    }
    return search_from_passed(t_s, passed);
  }

  /// A ramp in progress: from `from` to `to` over [start_s, start_s + duration_s). A copy of the
  /// change's numbers, so that it stays valid whatever happens to the schedule.
  struct Ramp {
    double from = 0.0;
    double to = 0.0;
    double start_s = 0.0;
    double duration_s = 1.0;
    Ramp() = default;
    Ramp(double from_value, const ScheduleChange& c)
        : from(from_value), to(c.value), start_s(c.time_s), duration_s(c.ramp_duration_s) {}
    /// r(t) for t in the ramp: the one formula of every ramp value.
    double value_at(double t_s) const { return from + (to - from) * (t_s - start_s) / duration_s; }
    double end_s() const { return start_s + duration_s; }
  };

  /// The ramp in which at(t_s, passed) just found t_s, if any (`passed` as at() left it).
  std::optional<Ramp> ramp_at(double t_s, std::size_t passed) const {
    if (passed >= changes_.size()) return std::nullopt;
    const ScheduleChange& c = changes_[passed];
    if (t_s < c.time_s || t_s >= end_of(passed)) return std::nullopt;
    return Ramp(passed == 0 ? initial_ : changes_[passed - 1].value, c);
  }

  /// How long the value that at(t_s, passed) just returned stays: the time of the next change
  /// (infinity after the last), or t_s itself while a ramp runs. `passed` as at() left it.
  double held_until(double t_s, std::size_t passed) const {
    if (passed >= changes_.size()) return std::numeric_limits<double>::infinity();
    const double next_s = changes_[passed].time_s;
    return t_s < next_s ? next_s : t_s;
  }

  double initial_value() const { return initial_; }
  const std::vector<ScheduleChange>& changes() const { return changes_; }

 private:
  double end_of(std::size_t i) const { return changes_[i].time_s + changes_[i].ramp_duration_s; }
  /// at() when t is in a ramp, has reached the next change, or has gone back.
  double search_from_passed(double t_s, std::size_t& passed) const;

  double initial_ = 0.0;
  std::vector<ScheduleChange> changes_;
};

}  // namespace quadforce
