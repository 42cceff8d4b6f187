// The sensor stage of the tick pipeline: what the controllers are given of the plant's true
// state. IdealSensors, the default, gives the true state itself (the paper's assumption). A
// sensor model (noise, bias, rate, delay) is another class with the same measure(): the pipeline
// calls it at every control update, between the plant and the controller.
#pragma once

#include "quadforce/model/math.hpp"
#include "quadforce/model/number.hpp"

namespace quadforce {

/// The plant at one tick as the sensors see it, or as they report it, per lane (T = double or
/// lanes). Frames and units as in ControllerInput (control/controller.hpp).
template <class T>
struct SensedState {
  /// The rigid-body state, in the integrator's layout (model/plant_rates.hpp, FlatState): the
  /// centre of gravity's position p_W (0-2, m) and velocity v_W (3-5, m/s), q_WB as x, y, z, w
  /// (6-9), the body rates w_B (10-12, rad/s). A pointer, not a copy: ideal sensors hand the
  /// integrator's own numbers over (a copy cost the lanes 13 vector stores per control update);
  /// a model that changes them points at numbers of its own.
  const T* state;
  T roll_rad, pitch_rad, yaw_rad;  ///< Z-Y-X Euler angles (rad); yaw unwrapped
  T roll_rate_rad_s, pitch_rate_rad_s, yaw_rate_rad_s;  ///< Euler-angle rates (rad/s)
  T cos_roll_cos_pitch;  ///< R_WB(2,2)
  T f_contact_N;         ///< normal contact force, compressive positive (N)
  T force_W_N[3];        ///< contact force on the vehicle, in W (N)
  T torque_B_Nm[3];      ///< contact torque about the centre of gravity, in B (N m)
};

/// Ideal sensors: the measurement is the truth.
struct IdealSensors {
  template <class T>
  [[gnu::always_inline]] static const SensedState<T>& measure(const SensedState<T>& truth) {
    return truth;
  }
};

/// The sensor models a scenario can choose (YAML `sensors.model`).
enum class SensorModel {
  kIdeal,  ///< IdealSensors: the controllers see the true state and the true contact force
};

/// The sensor stage's parameters (a model's own numbers go here too).
struct SensorParams {
  SensorModel model = SensorModel::kIdeal;
};

/// Calls f.template operator()<Sensors>() with the class of `model`: the one place that maps a
/// model to its class (the simulator compiles its loops for each).
template <class F>
decltype(auto) with_sensor_model(SensorModel model, F&& f) {
  switch (model) {
    case SensorModel::kIdeal: break;
  }
  return f.template operator()<IdealSensors>();
}

/// Keeps yaw continuous across the +-pi cut of atan2, for one lane or several.
template <class T>
class YawUnwrapper {
 public:
  explicit YawUnwrapper(const T& initial_yaw_rad) : unwrapped_(initial_yaw_rad) {}
  [[gnu::always_inline]] T update(const T& yaw_rad) {
    unwrapped_ += wrap_angle(T(yaw_rad - unwrapped_));
    return unwrapped_;
  }
  const T& unwrapped() const { return unwrapped_; }
  /// Lane `lane` starts again from yaw_rad (an episode of a batch restarting).
  void restart_lane(std::size_t lane, double yaw_rad) { set_lane(unwrapped_, lane, yaw_rad); }

 private:
  T unwrapped_;
};

}  // namespace quadforce
