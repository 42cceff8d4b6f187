// The horizontal position loop (not in the paper; docs/controllers.md#position-loop): from the
// errors of the centre of gravity's world x and y to the roll and pitch references of the
// paper's attitude PIDs, in front of them. Off by default: the paper's structure takes roll and
// pitch from their own schedules.
//
// The law, per world axis j in {x, y} (SI units, world W z up):
//   a_j = kp e_j + ki I_j - kd v_j,   e_j = r_j - p_j,   I_j = sum of e_j dt
// a desired horizontal acceleration (m/s^2), with the derivative on the measured velocity (a
// reference step does not kick). Its norm is limited to a_max = g tan(max_tilt), and the
// integral is clamped to |ki I_j| <= integral_limit and frozen at the updates where the limit
// clips (conditional integration: anti-windup both ways). Rotated into the heading frame (yaw
// psi; forward, left):
//   a_f = cos psi a_x + sin psi a_y,   a_l = -sin psi a_x + cos psi a_y
// and turned into the attitude whose tilt-compensated thrust (eq. 4 keeps its vertical part at
// m g) gives that acceleration. With R_WB = Rz(psi) Ry(theta) Rx(phi), the thrust direction in
// the heading frame is (cos phi sin theta, -sin phi, cos phi cos theta), so
//   theta_d = atan(a_f / g),   phi_d = atan(-a_l cos theta_d / g)
// exactly, and the tilt of that attitude is atan(|a| / g) <= max_tilt.
#pragma once

#include <cmath>
#include <limits>

#include "quadforce/control/pid.hpp"
#include "quadforce/model/number.hpp"

namespace quadforce {

/// Whether roll and pitch come from their schedules or from the position loop.
enum class HorizontalMode {
  kAttitude,  ///< the paper: roll and pitch track references.roll and references.pitch
  kPosition,  ///< the position loop tracks references.x and references.y
};

/// The position loop's parameters (YAML `controller.position`). The defaults place the
/// closed loop's poles, with the attitude loop taken as instantaneous, at s^2 + kd s + kp:
/// natural frequency 2 rad/s, damping ratio 0.7 (docs/controllers.md#position-loop).
struct PositionLoopParams {
  HorizontalMode mode = HorizontalMode::kAttitude;
  /// Desired horizontal acceleration (m/s^2) per m of error (kp, 1/s^2), per m s of its
  /// integral (ki, 1/s^3) and per m/s of velocity (kd, 1/s); integral_limit bounds |ki I| in
  /// m/s^2.
  PidGains gains{4.0, 0.0, 2.8};
  /// The largest tilt the loop asks for (rad), in (0, pi/2).
  double max_tilt_rad = 0.35;
};

/// The position loop's numbers per lane.
template <class T>
struct PositionLoopCoefficients {
  T kp, ki, kd;
  T integral_bound_m_s;         ///< |I_j| <= integral_limit / ki; infinite without a bound
  T max_acceleration_m_s2;      ///< a_max = g tan(max_tilt)
  T max_acceleration_sq_m2_s4;  ///< a_max^2
  T gravity_m_s2;
};

template <class T>
struct PositionLoopMemory {
  T integral_x_m_s, integral_y_m_s;  ///< I_x, I_y (m s)
};

/// The references and measurements of one update, per lane (world frame; yaw unwrapped).
template <class T>
struct PositionSignals {
  T x_ref_m, y_ref_m;
  T x_m, y_m;
  T vx_m_s, vy_m_s;
  T yaw_rad;
};

/// The attitude the position loop asks for (rad) and the acceleration behind it (m/s^2).
template <class T>
struct PositionLoopOutput {
  T roll_ref_rad, pitch_ref_rad;
  T ax_m_s2, ay_m_s2;  ///< after the tilt limit
};

/// One update of period dt_s (> 0). Written once for one lane or several.
template <class T>
[[gnu::always_inline]] inline PositionLoopOutput<T> position_law(
    const PositionLoopCoefficients<T>& c, PositionLoopMemory<T>& m, const PositionSignals<T>& s,
    double dt_s) {
  const T ex = s.x_ref_m - s.x_m;
  const T ey = s.y_ref_m - s.y_m;
  const T ix = clamp_lanes(T(m.integral_x_m_s + ex * dt_s), T(-c.integral_bound_m_s),
                           c.integral_bound_m_s);
  const T iy = clamp_lanes(T(m.integral_y_m_s + ey * dt_s), T(-c.integral_bound_m_s),
                           c.integral_bound_m_s);
  T ax = c.kp * ex + c.ki * ix - c.kd * s.vx_m_s;
  T ay = c.kp * ey + c.ki * iy - c.kd * s.vy_m_s;
  const T norm_sq = ax * ax + ay * ay;
  const Mask<T> clipped = norm_sq > c.max_acceleration_sq_m2_s4;
  if (any(clipped)) {
    const T norm = per_lane(norm_sq, [](double v) { return std::sqrt(v); });
    const T scale = select(clipped, T(c.max_acceleration_m_s2 / norm), broadcast<T>(1.0));
    ax = ax * scale;
    ay = ay * scale;
  }
  // Conditional integration: where the limit clips, the integral keeps its last value.
  m.integral_x_m_s = select(clipped, m.integral_x_m_s, ix);
  m.integral_y_m_s = select(clipped, m.integral_y_m_s, iy);

  const T cos_yaw = per_lane(s.yaw_rad, [](double v) { return std::cos(v); });
  const T sin_yaw = per_lane(s.yaw_rad, [](double v) { return std::sin(v); });
  const T a_forward = cos_yaw * ax + sin_yaw * ay;
  const T a_left = cos_yaw * ay - sin_yaw * ax;
  PositionLoopOutput<T> out;
  out.pitch_ref_rad = per_lane(T(a_forward / c.gravity_m_s2), [](double v) { return std::atan(v); });
  const T cos_pitch = per_lane(out.pitch_ref_rad, [](double v) { return std::cos(v); });
  out.roll_ref_rad =
      per_lane(T(-a_left * cos_pitch / c.gravity_m_s2), [](double v) { return std::atan(v); });
  out.ax_m_s2 = ax;
  out.ay_m_s2 = ay;
  return out;
}

/// The position loop's numbers of its parameters and gravity g (m/s^2).
inline PositionLoopCoefficients<double> position_loop_coefficients(const PositionLoopParams& p,
                                                                   double gravity_m_s2) {
  const double inf = std::numeric_limits<double>::infinity();
  const double a_max = gravity_m_s2 * std::tan(p.max_tilt_rad);
  return {p.gains.kp,
          p.gains.ki,
          p.gains.kd,
          p.gains.ki > 0.0 && p.gains.integral_limit < inf ? p.gains.integral_limit / p.gains.ki
                                                           : inf,
          a_max,
          a_max * a_max,
          gravity_m_s2};
}

}  // namespace quadforce
