// Parts of a run's loop that Simulator::run (one episode) and Simulator::run_batch (episodes in
// SIMD lanes) share: the envelope test, the yaw unwrapping and the running metrics. Internal to
// the simulator's sources.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>

#include "quadforce/model/number.hpp"
#include "quadforce/model/math.hpp"
#include "quadforce/sim/simulator.hpp"

namespace quadforce::episode {

/// The numbers of one state, for one lane or several: p_W (m), v_W (m/s), q_WB as x, y, z, w,
/// w_B (rad/s) and the rotor thrusts (N).
template <class T>
struct StateView {
  const T* p_W_m;
  const T* v_W_m_s;
  const T* q_WB;
  const T* w_B_rad_s;
  const T* rotor_thrust_N;
};

inline StateView<double> view_of(const VehicleState& x) {
  return {x.p_W_m.data(), x.v_W_m_s.data(), x.q_WB.coeffs().data(), x.w_B_rad_s.data(),
          x.rotor_thrust_N.data()};
}

template <class T>
[[gnu::always_inline]] inline T squared_norm3(const T* v) {
  return (v[0] * v[0] + v[1] * v[1]) + v[2] * v[2];
}

/// Whether every number of the state is finite: x - x is 0 exactly for finite x (no sum that
/// could overflow).
template <class T>
[[gnu::always_inline]] inline Mask<T> is_finite(const StateView<T>& x) {
  T zeros = broadcast<T>(0.0);
  for (int i = 0; i < 3; ++i) zeros += (x.p_W_m[i] - x.p_W_m[i]) + (x.v_W_m_s[i] - x.v_W_m_s[i]);
  for (int i = 0; i < 3; ++i) zeros += x.w_B_rad_s[i] - x.w_B_rad_s[i];
  for (int i = 0; i < 4; ++i) zeros += (x.q_WB[i] - x.q_WB[i]) + (x.rotor_thrust_N[i] - x.rotor_thrust_N[i]);
  return zeros == broadcast<T>(0.0);
}

/// cos(tilt) = R_WB(2,2) = 1 - 2 (qx^2 + qy^2) of a unit quaternion (x, y, z, w).
template <class T>
[[gnu::always_inline]] inline T cos_tilt_of(const T* q) {
  return 1.0 - 2.0 * (q[0] * q[0] + q[1] * q[1]);
}

// `&`, not `&&`: one template serves bool (one episode) and Lanes4 masks, for which `&&` is no
// mask operation. clang's -Wbitwise-instead-of-logical asks for `&&` on the bool instance.
#if defined(__clang__)
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wbitwise-instead-of-logical"
#endif
/// Whether the state is inside the envelope: finite, and distance, speed, body rate and tilt
/// within their bounds (squared norms against squared bounds: no square root).
template <class T>
[[gnu::always_inline]] inline Mask<T> inside_envelope(const EnvelopeLimits<T>& e,
                                                      const StateView<T>& x) {
  return is_finite(x) & (squared_norm3(x.p_W_m) <= e.max_distance_squared_m2) &
         (squared_norm3(x.v_W_m_s) <= e.max_speed_squared_m2_s2) &
         (squared_norm3(x.w_B_rad_s) <= e.max_body_rate_squared_rad2_s2) &
         (cos_tilt_of(x.q_WB) >= e.cos_max_tilt);
}
#if defined(__clang__)
#pragma clang diagnostic pop
#endif

/// Keeps yaw continuous across the +-pi cut of atan2, for one lane or several.
template <class T>
class YawUnwrapper {
 public:
  explicit YawUnwrapper(const T& initial_yaw_rad) : unwrapped_(initial_yaw_rad) {}
  [[gnu::always_inline]] T update(const T& yaw_rad) {
    unwrapped_ += wrap_angle(T(yaw_rad - unwrapped_));
    return unwrapped_;
  }

 private:
  T unwrapped_;
};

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

}  // namespace quadforce::episode
