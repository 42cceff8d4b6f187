#include "quadforce/sim/references.hpp"

#include <algorithm>
#include <optional>

namespace quadforce {

ReferencesAt scheduled_reference(const References& references, double t_s) {
  ReferencesAt r;
  r.z_m = references.z_m(t_s);
  r.roll_rad = references.roll_rad(t_s);
  r.pitch_rad = references.pitch_rad(t_s);
  r.yaw_rad = references.yaw_rad(t_s);
  r.force_N = references.force_N(t_s);
  r.x_m = references.x_m(t_s);
  r.y_m = references.y_m(t_s);
  return r;
}

void ReferenceTracker::refresh(double t_s) {
  all_from_s_ = -kNever;
  all_until_s_ = kNever;
  ramp_count_ = 0;
  for (std::size_t i = 0; i < kSchedules; ++i) {
    Held& h = held_[i];
    if (!(t_s >= h.from_s && t_s < h.until_s)) {
      const Schedule& s = schedule(i);
      value(i) = s.at(t_s, h.passed);
      const std::optional<Schedule::Ramp> ramp = s.ramp_at(t_s, h.passed);
      h.ramping = ramp.has_value();
      if (ramp) h.ramp = *ramp;
      h.from_s = t_s;
      h.until_s = ramp ? ramp->end_s() : s.held_until(t_s, h.passed);
    } else if (h.ramping) {
      value(i) = h.ramp.value_at(t_s);
    }
    if (h.ramping) ramping_[ramp_count_++] = i;
    all_from_s_ = std::max(all_from_s_, h.from_s);
    all_until_s_ = std::min(all_until_s_, h.until_s);
  }
}

}  // namespace quadforce
