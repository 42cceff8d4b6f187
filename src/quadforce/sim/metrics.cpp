#include "quadforce/sim/metrics.hpp"

#include <algorithm>
#include <array>

namespace quadforce {

const char* status_name(EpisodeStatus status) {
  switch (status) {
    case EpisodeStatus::kOk:
      return "ok";
    case EpisodeStatus::kUnstable:
      return "unstable";
    case EpisodeStatus::kNoContact:
      return "no_contact";
    case EpisodeStatus::kDiverged:
      return "diverged";
    case EpisodeStatus::kDrifted:
      return "drifted";
  }
  return "?";
}

namespace {

using Value = std::optional<double>;

// The definitions in full are in docs/outputs.md (summary.json); keep the two in step. The
// metrics with rules of their own, before and after the tick metrics (episode::kTickMetrics).
const std::array kRuledBefore{
    MetricField{"contact_time_s", "s", "first tick with a contact force f > 0",
                [](const RunSummary& r) -> Value { return r.contact_time_s; }},
    MetricField{"force_settling_after_contact_s", "s",
                "from first contact until f stays within metrics.force_band of f_d to the end",
                [](const RunSummary& r) -> Value { return r.force_settling_after_contact_s; }},
    MetricField{"force_settling_time_from_start_s", "s",
                "absolute time from which f stays within metrics.force_band of f_d to the end",
                [](const RunSummary& r) -> Value { return r.force_settling_time_from_start_s; }},
    MetricField{"impact_peak_force_N", "N",
                "largest f within metrics.impact_window after first contact",
                [](const RunSummary& r) -> Value { return r.impact_peak_force_N; }},
    MetricField{"impact_peak_time_s", "s", "the tick of impact_peak_force_N",
                [](const RunSummary& r) -> Value { return r.impact_peak_time_s; }},
    MetricField{"peak_force_N", "N", "largest f over the run",
                [](const RunSummary& r) -> Value { return r.peak_force_N; }},
    MetricField{"peak_force_time_s", "s", "the tick of peak_force_N",
                [](const RunSummary& r) -> Value { return r.peak_force_time_s; }},
    MetricField{"force_overshoot_N", "N", "peak_force_N minus f_d at that tick",
                [](const RunSummary& r) -> Value { return r.force_overshoot_N; }},
    MetricField{"contact_losses", "1", "times f > 0 became f = 0 after first contact",
                [](const RunSummary& r) -> Value { return double(r.contact_losses); }, true},
    MetricField{"force_error_zero_crossings", "1", "sign changes of f - f_d after first contact",
                [](const RunSummary& r) -> Value { return double(r.force_error_zero_crossings); },
                true},
    MetricField{"force_rms_error_N", "N", "RMS of f - f_d over metrics.final_window",
                [](const RunSummary& r) -> Value { return r.force_rms_error_N; }},
    MetricField{"rotor_saturation_s", "s",
                "time with a rotor command outside [thrust_min, thrust_max]",
                [](const RunSummary& r) -> Value { return r.rotor_saturation_s; }},
    MetricField{"final_force_N", "N", "mean f over metrics.final_window",
                [](const RunSummary& r) -> Value { return r.final_force_N; }},
};
template <std::size_t I>
Value plane_peak_force(const RunSummary& r) {
  return r.plane_peak_force_N[I];
}
template <std::size_t I>
Value plane_max_penetration(const RunSummary& r) {
  return r.plane_max_penetration_m[I];
}
static_assert(kMaxPlanes == 3, "a pair of fields per plane below");
const std::array kRuledAfter{
    MetricField{"tool_lateral_drift_m", "m",
                "largest displacement of the tool along the surface from its first contact point, "
                "in contact",
                [](const RunSummary& r) -> Value { return r.tool_lateral_drift_m; }},
    MetricField{"slip_time_s", "s",
                "time in contact with the tool faster than metrics.slip_speed along the surface",
                [](const RunSummary& r) -> Value { return r.slip_time_s; }},
    MetricField{"plane0_peak_force_N", "N", "largest normal force of environment.planes[0]",
                &plane_peak_force<0>},
    MetricField{"plane0_max_penetration_m", "m", "largest penetration of environment.planes[0]",
                &plane_max_penetration<0>},
    MetricField{"plane1_peak_force_N", "N", "largest normal force of environment.planes[1]",
                &plane_peak_force<1>},
    MetricField{"plane1_max_penetration_m", "m", "largest penetration of environment.planes[1]",
                &plane_max_penetration<1>},
    MetricField{"plane2_peak_force_N", "N", "largest normal force of environment.planes[2]",
                &plane_peak_force<2>},
    MetricField{"plane2_max_penetration_m", "m", "largest penetration of environment.planes[2]",
                &plane_max_penetration<2>},
    MetricField{"steps", "1", "RK4 steps taken",
                [](const RunSummary& r) -> Value { return double(r.physics_steps); }, true},
    MetricField{"diverged_time_s", "s", "time of the divergence (status diverged)",
                [](const RunSummary& r) -> Value { return r.diverged_time_s; }},
};

template <std::size_t I>
Value tick_metric_value(const RunSummary& r) {
  return r.*std::get<I>(episode::kTickMetrics).field;
}

using AllFields =
    std::array<MetricField, kRuledBefore.size() + episode::kTickMetricCount + kRuledAfter.size()>;

AllFields all_fields() {
  AllFields all;
  auto out = std::copy(kRuledBefore.begin(), kRuledBefore.end(), all.begin());
  episode::for_each_tick_metric([&](auto i, const auto& m) {
    *out++ = MetricField{m.name, m.unit, m.description, &tick_metric_value<i>};
  });
  std::copy(kRuledAfter.begin(), kRuledAfter.end(), out);
  return all;
}

}  // namespace

std::span<const MetricField> metric_fields() {
  static const auto fields = all_fields();
  return fields;
}

}  // namespace quadforce
