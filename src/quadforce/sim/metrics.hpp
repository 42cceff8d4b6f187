// The run's metrics (RunSummary), accumulated on every physics tick: the observe stage of the
// tick pipeline. Their definitions are in docs/outputs.md (summary.json); metric_fields() is
// the one table of them that summary.json, results.csv and the CLI's printout read.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <string>

#include "quadforce/model/math.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce {

/// How a run ended, judged from its metrics (docs/outputs.md, "status").
enum class EpisodeStatus {
  kOk,
  kUnstable,   ///< the force or the altitude keeps oscillating at the end (non-decaying)
  kNoContact,  ///< a force task (f_d > 0 at some tick) that never touches
  kDiverged,   ///< left the envelope or became non-finite; the metrics are those up to then
};
/// "ok", "unstable", "no_contact", "diverged".
const char* status_name(EpisodeStatus status);

/// Metrics of one run, computed on every physics tick (not on the output samples). Times are
/// absolute (from t = 0) unless the name says otherwise. A diverged run holds the metrics of
/// the ticks before its divergence.
struct RunSummary {
  EpisodeStatus status = EpisodeStatus::kOk;
  /// RK4 steps taken: N = duration / physics_dt, fewer for a diverged run.
  long long physics_steps = 0;
  std::optional<double> contact_time_s;  ///< first tick with a contact force > 0
  /// Settling: from force_settling_time_from_start_s on, every tick has |f - f_d| <=
  /// force_band |f_d| up to the end; null when the last tick is outside the band, and for an
  /// unstable or diverged run.
  std::optional<double> force_settling_time_from_start_s;
  /// force_settling_time_from_start_s - contact_time_s; null without contact or settling.
  std::optional<double> force_settling_after_contact_s;
  /// Largest contact force within metrics.impact_window of first contact, and its first tick;
  /// null without contact.
  std::optional<double> impact_peak_force_N;
  std::optional<double> impact_peak_time_s;
  double peak_force_N = 0.0;       ///< largest contact force over the run (0 without contact)
  double peak_force_time_s = 0.0;  ///< its first tick (0 without contact)
  double force_overshoot_N = 0.0;  ///< peak force minus the desired force at that tick
  long long contact_losses = 0;    ///< ticks after first contact where f > 0 turned into f = 0
  long long force_error_zero_crossings = 0;  ///< sign changes of f - f_d after first contact
  /// Over the ticks with t >= duration - metrics.final_window: RMS of f - f_d and mean of f;
  /// null when there is no such tick (a run diverged before the window).
  std::optional<double> force_rms_error_N;
  std::optional<double> final_force_N;
  /// Time during which at least one rotor's held command lies outside [thrust_min,
  /// thrust_max] (s): physics_dt per step whose command the limits clip.
  double rotor_saturation_s = 0.0;
  double final_z_m = 0.0;  ///< altitude at the last tick
  double max_penetration_m = 0.0;
  double max_tilt_rad = 0.0;
  double yaw_rmse_rad = 0.0;  ///< RMS of yaw_ref - yaw, wrapped into [-pi, pi)
  std::optional<double> diverged_time_s;  ///< the time of the divergence (status kDiverged)
  std::string diverged_cause;             ///< what diverged (empty unless kDiverged)
};

/// One metric of RunSummary, as summary.json and results.csv name it.
struct MetricField {
  const char* name;         ///< the key in summary.json and the column of results.csv
  const char* unit;         ///< SI unit, "1" for counts
  const char* description;  ///< one line
  std::optional<double> (*value)(const RunSummary&);  ///< nullopt: JSON null, empty CSV field
  bool is_count = false;    ///< a whole number (written without a fraction in JSON)
};

/// Every metric, in the order of summary.json and results.csv (status is apart: a text).
std::span<const MetricField> metric_fields();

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
  double z_ref_m;        ///< the altitude reference of the last control update
  bool rotor_saturated;  ///< the held command is clipped by the thrust limits
};

/// Running metrics over every physics tick. Per tick only compares, adds and a few products:
/// no trajectory is stored. The oscillation rule's windows are fixed from the duration, so
/// that it needs two running maxima and two crossing counters.
class MetricsAccumulator {
 public:
  MetricsAccumulator(const MetricsParams& p, double duration_s, double physics_dt_s)
      : band_(p.force_band),
        impact_window_s_(p.impact_window_s),
        final_window_start_s_(duration_s - p.final_window_s),
        altitude_band_m_(p.altitude_band_m),
        physics_dt_s_(physics_dt_s) {
    // Not judged when the run is shorter than both windows.
    const double w = p.oscillation_window_s;
    judged_ = duration_s >= 2.0 * w;
    previous_window_start_s_ = judged_ ? duration_s - 2.0 * w : kNever;
    last_window_start_s_ = judged_ ? duration_s - w : kNever;
    end_windows_start_s_ = std::min(final_window_start_s_, previous_window_start_s_);
  }

  void add(const TickSignals& s) {
    const double t = s.t_s;
    const double f = s.f_contact_N;
    const double f_d = s.f_desired_N;
    const double e = f - f_d;
    force_task_ |= f_d > 0.0;
    if (contact_) [[likely]] {
      if (t <= impact_end_s_ && f > impact_peak_N_) {
        impact_peak_N_ = f;
        summary_.impact_peak_time_s = t;
      }
      const bool touching = f > 0.0;
      summary_.contact_losses += was_touching_ && !touching;
      was_touching_ = touching;
      // A sign change of e against the last nonzero e (e = 0 exactly is no sign).
      summary_.force_error_zero_crossings += e * last_error_N_ < 0.0;
      last_error_N_ = e != 0.0 ? e : last_error_N_;
    } else if (f > 0.0) {
      contact_ = true;
      was_touching_ = true;
      last_error_N_ = e;
      summary_.contact_time_s = t;
      impact_end_s_ = t + impact_window_s_;
      impact_peak_N_ = f;
      summary_.impact_peak_time_s = t;
    }
    if (f > summary_.peak_force_N) {
      summary_.peak_force_N = f;
      summary_.peak_force_time_s = t;
      summary_.force_overshoot_N = e;
    }
    // Settling: the time of the first tick of the last stretch in the band.
    const bool outside = std::abs(e) > band_ * std::abs(f_d);
    in_band_since_s_ = !outside && !in_band_ ? t : in_band_since_s_;
    in_band_ = !outside;
    // The windows at the end of the run: one test on the usual path.
    if (t >= end_windows_start_s_) [[unlikely]] {
      if (t >= final_window_start_s_) {
        final_force_sum_ += f;
        final_error_square_sum_ += e * e;
        ++final_count_;
      }
      if (t >= previous_window_start_s_) observe_oscillation(t, e, outside, s.z_ref_m - s.z_m);
    }
    saturated_ticks_ += s.rotor_saturated;
    last_saturated_ = s.rotor_saturated;
    summary_.max_penetration_m = std::max(summary_.max_penetration_m, s.penetration_m);
    // The angle itself is taken once, at the end.
    min_cos_tilt_ = std::min(min_cos_tilt_, s.cos_tilt);
    // Wrapped like the yaw controller's error: a reference a full turn away is no error.
    const double yaw_error = wrap_angle(s.yaw_ref_rad - s.yaw_rad);
    yaw_square_sum_ += yaw_error * yaw_error;
    ++count_;
    summary_.final_z_m = s.z_m;
  }

  /// The summary after `physics_steps` RK4 steps. `completed`: the run reached its duration
  /// (its last tick starts no step, so its command counts for no saturation time); else it
  /// diverged, and the caller sets the status and the divergence.
  [[gnu::noinline]] RunSummary finish(long long physics_steps, bool completed) {
    RunSummary r = summary_;
    r.physics_steps = physics_steps;
    if (r.contact_time_s) r.impact_peak_force_N = impact_peak_N_;
    // An oscillating run may end while it passes through the band, and a diverged one ends
    // early: neither has settled.
    const bool oscillates = oscillating();
    if (in_band_ && completed && !oscillates) {
      r.force_settling_time_from_start_s = in_band_since_s_;
      if (r.contact_time_s) r.force_settling_after_contact_s = in_band_since_s_ - *r.contact_time_s;
    }
    if (final_count_ > 0) {
      r.final_force_N = final_force_sum_ / double(final_count_);
      r.force_rms_error_N = std::sqrt(final_error_square_sum_ / double(final_count_));
    }
    const long long saturated_steps = saturated_ticks_ - (completed && last_saturated_ ? 1 : 0);
    r.rotor_saturation_s = double(saturated_steps) * physics_dt_s_;
    r.yaw_rmse_rad = count_ > 0 ? std::sqrt(yaw_square_sum_ / double(count_)) : 0.0;
    r.max_tilt_rad = std::acos(std::clamp(min_cos_tilt_, -1.0, 1.0));
    if (force_task_ && !r.contact_time_s) {
      r.status = EpisodeStatus::kNoContact;
    } else if (oscillates) {
      r.status = EpisodeStatus::kUnstable;
    }
    return r;
  }

 private:
  static constexpr double kNever = std::numeric_limits<double>::infinity();

  /// One error signal over the two windows: max |e| in each, sign changes in the last.
  struct WindowedError {
    double previous_max = 0.0;  ///< over [T - 2W, T - W)
    double last_max = 0.0;      ///< over [T - W, T]
    long long last_crossings = 0;
    int last_sign = 0;
    bool outside_band = false;  ///< some tick of the last window outside the band

    void add(bool in_last, double abs_e, int sign, bool outside) {
      if (!in_last) {
        previous_max = std::max(previous_max, abs_e);
        return;
      }
      last_max = std::max(last_max, abs_e);
      outside_band |= outside;
      if (sign != 0) {
        last_crossings += sign == -last_sign;
        last_sign = sign;
      }
    }
    /// At least two sign changes, an envelope that does not decay (>= 90 % of the previous
    /// window's), and outside the band.
    bool oscillating() const {
      return last_crossings >= 2 && last_max >= 0.9 * previous_max && outside_band;
    }
  };

  void observe_oscillation(double t, double e, bool outside, double e_z) {
    const bool in_last = t >= last_window_start_s_;
    // The force is judged only with contact before both windows.
    if (summary_.contact_time_s && *summary_.contact_time_s < previous_window_start_s_) {
      force_.add(in_last, std::abs(e), (e > 0.0) - (e < 0.0), outside);
    }
    const double abs_z = std::abs(e_z);
    altitude_.add(in_last, abs_z, (e_z > 0.0) - (e_z < 0.0), abs_z > altitude_band_m_);
  }

  bool oscillating() const {
    if (!judged_) return false;
    const bool force = force_task_ && summary_.contact_time_s &&
                       *summary_.contact_time_s < previous_window_start_s_ && force_.oscillating();
    return force || altitude_.oscillating();
  }

  RunSummary summary_;
  double band_;
  double impact_window_s_;
  double final_window_start_s_;
  double altitude_band_m_;
  double physics_dt_s_;
  bool judged_ = false;
  double previous_window_start_s_ = kNever;
  double last_window_start_s_ = kNever;
  double end_windows_start_s_ = kNever;  ///< the earlier of the final and oscillation windows
  double impact_end_s_ = 0.0;
  double impact_peak_N_ = 0.0;
  bool force_task_ = false;
  bool contact_ = false;
  bool was_touching_ = false;
  double last_error_N_ = 0.0;  ///< the last nonzero f - f_d after first contact
  bool in_band_ = false;
  double in_band_since_s_ = 0.0;
  double final_force_sum_ = 0.0;
  double final_error_square_sum_ = 0.0;
  long long final_count_ = 0;
  long long saturated_ticks_ = 0;
  bool last_saturated_ = false;
  WindowedError force_;
  WindowedError altitude_;
  double yaw_square_sum_ = 0.0;
  long long count_ = 0;
  double min_cos_tilt_ = 1.0;
};

}  // namespace episode
}  // namespace quadforce
