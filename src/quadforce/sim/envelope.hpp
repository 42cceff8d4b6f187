// The envelope: bounds past which a run is declared diverged and stopped, tested after every
// physics step on one lane or several.
#pragma once

#include <stdexcept>
#include <string>

#include "quadforce/model/number.hpp"
#include "quadforce/model/plant.hpp"

namespace quadforce {

/// Thrown when a run leaves the envelope or its state stops being finite.
class SimulationDiverged : public std::runtime_error {
 public:
  SimulationDiverged(double t_s, const std::string& cause);
  double time_s() const { return time_s_; }
  const std::string& cause() const { return cause_; }

 private:
  double time_s_;
  std::string cause_;
};

/// The envelope's bounds per lane (T = double or Lanes4), squared where the test compares
/// squared norms (no square root on the usual path).
template <class T>
struct EnvelopeLimits {
  T max_distance_squared_m2;
  T max_speed_squared_m2_s2;
  T max_body_rate_squared_rad2_s2;
  T cos_max_tilt;
};

// `episode`: what the engine's tick computes of one episode's state, written on the number
// type (one episode, or four in lanes); not a type, the name of the pieces of a tick.
namespace episode {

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

}  // namespace episode
}  // namespace quadforce
