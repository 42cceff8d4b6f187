// The sensor stage of the engine's tick: what the controllers are given of the plant's true
// state. A model may hold per-lane state (a delay line, a filter, a random stream), restarted
// with the episode, and sample at its own rate: the engine calls sample() at every physics tick
// and measure() at every control update, between the plant and the controller. The truth
// (trajectory, metrics, Python's state) never passes through it. IdealSensors, the default,
// gives the true state itself (the paper's assumption) and costs nothing; SampledForceSensor
// samples, holds and delays the contact wrench.
//
// A new model, in 3 files: its class here (State, sample, measure, force_reading) with its
// enum value, parameters and with_sensor_model's case; its keys in io/scenario_schema.cpp; its
// cross-key checks in kinds/scenario_check.cpp.
#pragma once

#include <cmath>
#include <cstddef>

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

/// The sensor stage's parameters (YAML `sensors`; docs/scenario-format.md). A model's own
/// numbers go here too; lanes share a batch only with equal parameters.
enum class SensorModel {
  kIdeal,         ///< IdealSensors: the controllers see the true state and the true contact force
  kSampledForce,  ///< SampledForceSensor: the contact wrench sampled, held and delayed
};

struct SensorParams {
  SensorModel model = SensorModel::kIdeal;
  /// kSampledForce: the period of the force/torque sensor's samples (s), a whole number of
  /// physics steps.
  double force_sample_period_s = 0.001;
  /// kSampledForce: the transport delay from a sample to the controller (s), a whole number of
  /// physics steps.
  double force_delay_s = 0.0;
  bool operator==(const SensorParams&) const = default;
};

/// A sensor model's interface, for the engine's tick (engine/advance.hpp): per-lane State<T>
/// (numbers of T only, zeroed at an episode's restart), sample() at every physics tick after
/// the sense stage (kStateful), measure() at a control update (a reference to the truth, or a
/// value; kMeasuresTheTruth: the truth itself, which drivers then keep once), and
/// force_reading() of one lane for the trajectory's f_measured column. `plan`: the model's
/// parameters in physics ticks (SensorPlan::of).
struct SensorPlan {
  long long force_sample_every = 1;  ///< force_sample_period / physics_dt
  long long force_delay_ticks = 0;   ///< force_delay / physics_dt
  static SensorPlan of(const SensorParams& p, double physics_dt_s) {
    return {std::llround(p.force_sample_period_s / physics_dt_s),
            std::llround(p.force_delay_s / physics_dt_s)};
  }
};

/// Ideal sensors: the measurement is the truth, at no cost.
struct IdealSensors {
  static constexpr bool kStateful = false;  ///< sample() does nothing: the engine skips it
  /// measure() is the truth itself: a driver keeps one copy for both.
  static constexpr bool kMeasuresTheTruth = true;
  template <class T>
  struct State {};
  template <class T>
  [[gnu::always_inline]] static void sample(State<T>&, const SensedState<T>&, const T&,
                                            const SensorPlan&) {}
  template <class T>
  [[gnu::always_inline]] static const SensedState<T>& measure(const State<T>&,
                                                              const SensedState<T>& truth,
                                                              const T&, const SensorPlan&) {
    return truth;
  }
  template <class T>
  static double force_reading(const State<T>&, const SensedState<T>& truth, const T&,
                              const SensorPlan&, std::size_t lane) {
    return lane_value(truth.f_contact_N, lane);
  }
};

/// A force/torque sensor at the tool (the state stays ideal): the contact wrench (f_contact,
/// force_W, torque_B) is sampled every `force_sample_every` ticks, at the ticks k with k mod m
/// = 0, and reaches the controller `force_delay_ticks` = d ticks later. At tick k it reads the
/// sample of tick j = m floor((k - d) / m), held until the next one arrives; before the first
/// sample arrives (k < d) it reads 0, nothing having reached it yet. A zero-order hold behind a
/// pure delay of whole physics steps, the usual discrete model of a digital sensor's sampling
/// and latency (Franklin, Powell and Workman, Digital Control of Dynamic Systems, 3rd ed.,
/// 1998). The samples in flight wait in a ring per lane, restarted with the episode.
struct SampledForceSensor {
  static constexpr bool kStateful = true;
  static constexpr bool kMeasuresTheTruth = false;
  static constexpr std::size_t kWrench = 7;        ///< f_contact, force_W (3), torque_B (3)
  static constexpr long long kCapacity = 64;       ///< samples in flight, at most
  /// The largest delay a plan may ask, in samples: the ring holds the one read and those after.
  static constexpr long long kMaxDelaySamples = kCapacity - 2;

  template <class T>
  struct State {
    T ring[kCapacity][kWrench];  ///< sample n at n mod kCapacity
  };
  template <class T>
  static void sample(State<T>& s, const SensedState<T>& truth, const T& tick,
                     const SensorPlan& plan) {
    for (std::size_t lane = 0; lane < kLanesOf<T>; ++lane) {
      const long long k = static_cast<long long>(lane_value(tick, lane));
      if (k % plan.force_sample_every != 0) continue;
      T* slot = s.ring[(k / plan.force_sample_every) % kCapacity];
      set_lane(slot[0], lane, lane_value(truth.f_contact_N, lane));
      for (std::size_t i = 0; i < 3; ++i) {
        set_lane(slot[1 + i], lane, lane_value(truth.force_W_N[i], lane));
        set_lane(slot[4 + i], lane, lane_value(truth.torque_B_Nm[i], lane));
      }
    }
  }
  /// The wrench the sensor shows at `tick`, lane `lane`; null before the first sample arrives.
  template <class T>
  static const T* arrived(const State<T>& s, const T& tick, const SensorPlan& plan,
                          std::size_t lane) {
    const long long since = static_cast<long long>(lane_value(tick, lane)) - plan.force_delay_ticks;
    if (since < 0) return nullptr;
    return s.ring[(since / plan.force_sample_every) % kCapacity];
  }
  template <class T>
  static SensedState<T> measure(const State<T>& s, const SensedState<T>& truth, const T& tick,
                                const SensorPlan& plan) {
    SensedState<T> m = truth;
    for (std::size_t lane = 0; lane < kLanesOf<T>; ++lane) {
      const T* w = arrived(s, tick, plan, lane);
      set_lane(m.f_contact_N, lane, w != nullptr ? lane_value(w[0], lane) : 0.0);
      for (std::size_t i = 0; i < 3; ++i) {
        set_lane(m.force_W_N[i], lane, w != nullptr ? lane_value(w[1 + i], lane) : 0.0);
        set_lane(m.torque_B_Nm[i], lane, w != nullptr ? lane_value(w[4 + i], lane) : 0.0);
      }
    }
    return m;
  }
  template <class T>
  static double force_reading(const State<T>& s, const SensedState<T>&, const T& tick,
                              const SensorPlan& plan, std::size_t lane) {
    const T* w = arrived(s, tick, plan, lane);
    return w != nullptr ? lane_value(w[0], lane) : 0.0;
  }
};

/// Calls f.template operator()<Sensors>() with the class of `model`: the one place that maps a
/// model to its class (the engine compiles its loops for each).
template <class F>
decltype(auto) with_sensor_model(SensorModel model, F&& f) {
  switch (model) {
    case SensorModel::kIdeal: break;
    case SensorModel::kSampledForce: return f.template operator()<SampledForceSensor>();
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
