// The run's metrics (RunSummary), accumulated on every physics tick: the observe stage of the
// tick pipeline.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>

#include "quadforce/model/math.hpp"

namespace quadforce {

/// Metrics of one run, computed on every physics tick (not on the output samples).
struct RunSummary {
  long long physics_steps = 0;
  std::optional<double> contact_time_s;  ///< first tick with a contact force > 0
  double peak_force_N = 0.0;
  double peak_force_time_s = 0.0;
  double force_overshoot_N = 0.0;  ///< peak force minus the desired force at that tick
  /// Largest contact force within kImpactWindow_s of first contact (the impact; 0 without
  /// contact), and its time.
  double impact_peak_force_N = 0.0;
  std::optional<double> impact_peak_time_s;
  static constexpr double kImpactWindow_s = 1.0;
  /// Last tick with |f - f_d| > 5 % of |f_d|; nullopt if the run ends outside the band.
  std::optional<double> force_settling_time_s;
  double final_force_N = 0.0;  ///< mean contact force over the last second
  double final_z_m = 0.0;
  double max_penetration_m = 0.0;
  double max_tilt_rad = 0.0;
  double yaw_rmse_rad = 0.0;  ///< RMS of yaw_ref - yaw, wrapped into [-pi, pi)
};

namespace episode {

/// What the metrics read at one tick.
struct TickSignals {
  double t_s;
  double f_contact_N;
  double f_desired_N;
  double penetration_m;
  double cos_tilt;
  double yaw_ref_rad;
  double yaw_rad;  ///< unwrapped
  double z_m;
};

/// Running metrics over every physics tick.
class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(double duration_s) : final_window_start_s_(duration_s - 1.0) {}

  void add(const TickSignals& s) {
    const double f = s.f_contact_N;
    const double f_d = s.f_desired_N;
    if (!summary_.contact_time_s && f > 0.0) summary_.contact_time_s = s.t_s;
    if (summary_.contact_time_s &&
        s.t_s <= *summary_.contact_time_s + RunSummary::kImpactWindow_s &&
        f > summary_.impact_peak_force_N) {
      summary_.impact_peak_force_N = f;
      summary_.impact_peak_time_s = s.t_s;
    }
    if (f > summary_.peak_force_N) {
      summary_.peak_force_N = f;
      summary_.peak_force_time_s = s.t_s;
      summary_.force_overshoot_N = f - f_d;
    }
    last_tick_outside_band_ = std::abs(f - f_d) > 0.05 * std::abs(f_d);
    if (last_tick_outside_band_) last_outside_time_s_ = s.t_s;
    if (s.t_s >= final_window_start_s_) {
      final_force_sum_ += f;
      ++final_count_;
    }
    summary_.max_penetration_m = std::max(summary_.max_penetration_m, s.penetration_m);
    // The angle itself is taken once, at the end.
    min_cos_tilt_ = std::min(min_cos_tilt_, s.cos_tilt);
    // Wrapped like the yaw controller's error: a reference a full turn away is no error.
    const double yaw_error = wrap_angle(s.yaw_ref_rad - s.yaw_rad);
    yaw_square_sum_ += yaw_error * yaw_error;
    ++count_;
    summary_.final_z_m = s.z_m;
  }

  RunSummary finish(long long physics_steps) {
    summary_.physics_steps = physics_steps;
    if (!last_tick_outside_band_) summary_.force_settling_time_s = last_outside_time_s_;
    summary_.final_force_N = final_count_ > 0 ? final_force_sum_ / double(final_count_) : 0.0;
    summary_.yaw_rmse_rad = std::sqrt(yaw_square_sum_ / double(count_));
    summary_.max_tilt_rad = std::acos(std::clamp(min_cos_tilt_, -1.0, 1.0));
    return summary_;
  }

 private:
  RunSummary summary_;
  double final_window_start_s_;
  bool last_tick_outside_band_ = false;
  double last_outside_time_s_ = 0.0;
  double final_force_sum_ = 0.0;
  long long final_count_ = 0;
  double yaw_square_sum_ = 0.0;
  long long count_ = 0;
  double min_cos_tilt_ = 1.0;
};

}  // namespace episode
}  // namespace quadforce
