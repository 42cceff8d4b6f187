#include "quadforce/tune/metric_value.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

namespace quadforce::tune {
namespace {

// The names of issue 16's common table that today's RunSummary can give. The others
// (contact_losses, force_error_zero_crossings, force_rms_error_N, rotor_saturation_s,
// diverged_time_s) are not computed yet, so an expression cannot name them.
constexpr std::array<std::string_view, 14> kNames{
    "contact_time_s",
    "force_settling_after_contact_s",
    "force_settling_time_from_start_s",
    "impact_peak_force_N",
    "impact_peak_time_s",
    "peak_force_N",
    "peak_force_time_s",
    "force_overshoot_N",
    "final_force_N",
    "final_z_m",
    "max_penetration_m",
    "max_tilt_rad",
    "yaw_rmse_rad",
    "steps",
};

}  // namespace

std::span<const std::string_view> metric_names() { return kNames; }

std::optional<double> metric_value(const sweep::RunOutcome& outcome, std::string_view name) {
  if (std::find(kNames.begin(), kNames.end(), name) == kNames.end()) {
    throw std::invalid_argument("metric_value: unknown metric " + std::string(name));
  }
  if (outcome.status != sweep::RunStatus::kOk) return std::nullopt;
  const RunSummary& r = outcome.summary;
  if (name == "contact_time_s") return r.contact_time_s;
  if (name == "force_settling_after_contact_s") {
    // RunSummary's settling time is absolute (the last tick outside the band); before first
    // contact the force (0) is outside the band of any f_d != 0, so it is not before contact.
    if (!r.contact_time_s || !r.force_settling_time_s) return std::nullopt;
    return std::max(0.0, *r.force_settling_time_s - *r.contact_time_s);
  }
  if (name == "force_settling_time_from_start_s") return r.force_settling_time_s;
  if (name == "impact_peak_force_N") {
    if (!r.impact_peak_time_s) return std::nullopt;  // no contact: no impact
    return r.impact_peak_force_N;
  }
  if (name == "impact_peak_time_s") return r.impact_peak_time_s;
  if (name == "peak_force_N") return r.peak_force_N;
  if (name == "peak_force_time_s") return r.peak_force_time_s;
  if (name == "force_overshoot_N") return r.force_overshoot_N;
  if (name == "final_force_N") return r.final_force_N;
  if (name == "final_z_m") return r.final_z_m;
  if (name == "max_penetration_m") return r.max_penetration_m;
  if (name == "max_tilt_rad") return r.max_tilt_rad;
  if (name == "yaw_rmse_rad") return r.yaw_rmse_rad;
  return static_cast<double>(r.physics_steps);  // "steps"
}

}  // namespace quadforce::tune
