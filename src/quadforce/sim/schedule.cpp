#include "quadforce/sim/schedule.hpp"

#include <stdexcept>
#include <utility>

namespace quadforce {

Schedule::Schedule(double initial_value, std::vector<ScheduleChange> changes)
    : initial_(initial_value), changes_(std::move(changes)) {
  double earliest_next = -1e300;
  for (const ScheduleChange& c : changes_) {
    if (c.ramp_duration_s < 0.0) throw std::invalid_argument("Schedule: negative ramp duration");
    if (c.time_s < earliest_next) {
      throw std::invalid_argument("Schedule: changes out of order or overlapping a ramp");
    }
    earliest_next = c.time_s + c.ramp_duration_s;
  }
}

double Schedule::operator()(double t_s) const {
  std::size_t passed = 0;
  return search_from_passed(t_s, passed);
}

double Schedule::search_from_passed(double t_s, std::size_t& passed) const {
  // Changes end in order (the constructor checks it): if the last one counted as passed is
  // still over at t, so are all before it.
  if (passed > changes_.size() || (passed > 0 && t_s < end_of(passed - 1))) passed = 0;
  double value = passed == 0 ? initial_ : changes_[passed - 1].value;
  for (std::size_t i = passed; i < changes_.size(); ++i) {
    const ScheduleChange& c = changes_[i];
    if (t_s < c.time_s) break;
    if (t_s >= end_of(i)) {
      value = c.value;
      passed = i + 1;
    } else {
      return Ramp(value, c).value_at(t_s);
    }
  }
  return value;
}

}  // namespace quadforce
