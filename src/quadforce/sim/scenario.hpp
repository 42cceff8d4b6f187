// A complete description of one run, as plain validated data (no file format here: the io
// layer reads and writes it).
#pragma once

#include <string>

#include "quadforce/control/flight_controller.hpp"
#include "quadforce/control/force_controller.hpp"
#include "quadforce/model/plant.hpp"
#include "quadforce/sim/controller_params.hpp"
#include "quadforce/sim/schedule.hpp"
#include "quadforce/sim/sensors.hpp"

namespace quadforce {

/// duration, physics_dt and control_dt are required keys of a scenario file: these values are
/// only what C++ code gets from TimeSettings{}. output_dt_s defaults to control_dt_s in a file.
struct TimeSettings {
  double duration_s = 30.0;
  double physics_dt_s = 0.001;  ///< RK4 step
  double control_dt_s = 0.001;  ///< an integer multiple of physics_dt_s
  double output_dt_s = 0.001;   ///< trajectory sample period, an integer multiple of physics_dt_s
};

/// Integer tick counts derived from TimeSettings; the simulator runs on these, never on an
/// accumulated time, so that every run is repeatable to the bit.
struct TickPlan {
  long long physics_steps = 0;
  long long control_every = 1;
  long long output_every = 1;
};

/// The most physics steps one run may have: 10^10. At the 3 to 20 M steps/s one core reaches
/// (docs/performance.md) that is 10 minutes to an hour of CPU for one run, and with the default
/// physics_dt = 1 ms it is 116 days of simulated time: a larger count is a typing error (a
/// duration in ms, a physics_dt in s for ms), not a study. Counts this small also keep every
/// tick index exact in a double (2^53 = 9e15), and so every t = k dt repeatable.
inline constexpr long long kMaxPhysicsSteps = 10'000'000'000;

/// Accepted physics step (s). Below 1 us the step resolves nothing the model has (the fastest
/// dynamics, a rotor lag or a stiff ceiling, are in ms) and steps of rounding noise pile up;
/// above 1 s RK4 cannot follow the attitude loop at all. The bounds also keep the tick rate
/// 1 / physics_dt a plain number (no denormal periods, no overflowing counts).
inline constexpr double kMinPhysicsDt_s = 1e-6;
inline constexpr double kMaxPhysicsDt_s = 1.0;

/// numerator / denominator if it is a whole number in [1, kMaxPhysicsSteps] within a relative
/// 1e-9, else 0. The one rule for "a multiple of the physics step" (and for a whole number of
/// ticks per second). A ratio beyond the limit (or not finite) gives 0 without being converted
/// to an integer, so that no double outside the range of long long is ever cast.
long long whole_ratio(double numerator, double denominator);

/// Whether numerator / denominator is more than kMaxPhysicsSteps (or not a finite number): a
/// count of physics steps past the limit.
bool exceeds_step_limit(double numerator, double denominator);

/// Ticks of a TimeSettings; throws std::invalid_argument if physics_dt is outside
/// [kMinPhysicsDt_s, kMaxPhysicsDt_s], if a count exceeds kMaxPhysicsSteps, or if a period is
/// not a positive integer multiple of the physics step (whole_ratio).
TickPlan tick_plan(const TimeSettings& time);

/// Bounds past which a run is declared diverged and stopped.
struct Envelope {
  double max_distance_m = 1000.0;         ///< |p_W| from the world origin (m)
  double max_speed_m_s = 100.0;           ///< |v_W| (m/s)
  double max_body_rate_rad_s = 100.0;     ///< |w_B| (rad/s)
  double max_tilt_rad = 80.0 * kPi / 180.0;  ///< angle between z_B and z_W (rad)
};

/// z_m is a required key of a scenario file (its value here is only what C++ code gets).
struct References {
  Schedule z_m{0.0};
  Schedule roll_rad{0.0};
  Schedule pitch_rad{0.0};
  Schedule yaw_rad{0.0};
  Schedule force_N{0.0};  ///< desired contact force f_d (N, compressive positive)
  /// The centre of gravity's world x and y (m): tracked by the position loop
  /// (controller.horizontal position), refused without it.
  Schedule x_m{0.0};
  Schedule y_m{0.0};
};

/// The run starts from this state; rotor thrusts start at the first control command.
struct InitialState {
  Vec3 position_W_m = Vec3::Zero();
  Vec3 velocity_W_m_s = Vec3::Zero();
  EulerZYX attitude;
  Vec3 body_rates_B_rad_s = Vec3::Zero();
};

/// How the run's metrics are taken (sim/metrics.hpp; YAML `metrics:`; docs/outputs.md).
struct MetricsParams {
  /// Half-width of the force band, as a fraction of |f_d|: a tick is "in the band" when
  /// |f - f_d| <= force_band |f_d|. Settling is judged against it.
  double force_band = 0.05;
  double impact_window_s = 1.0;       ///< the impact peak is the largest force in this time after first contact (s)
  double final_window_s = 1.0;        ///< final_force_N and force_rms_error_N: the last this many s
  double oscillation_window_s = 5.0;  ///< W of the `unstable` rule: [T - 2W, T - W) vs [T - W, T] (s)
  double altitude_band_m = 0.01;      ///< |z_ref - z| below this never counts as oscillating (m)
  /// A run whose tool_lateral_drift_m exceeds this is `drifted` (m): the tool did not hold its
  /// place on the surface.
  double drift_limit_m = 0.01;
  /// slip_time_s counts the ticks in contact whose tool speed along the surface exceeds this
  /// (m/s).
  double slip_speed_m_s = 0.001;
};

struct Scenario {
  std::string name;
  std::string description;
  TimeSettings time;
  PlantModel plant;
  /// The controller that flies the run: a kind registered in kinds/controller_registry.hpp
  /// (YAML `controller.kind`). "paper", the default, is the paper's controller built from
  /// `gains` and `force_control`; other kinds read what they need of the scenario.
  std::string controller_kind = "paper";
  /// The values of the parameters controller_kind declares (YAML `controller.params`; the
  /// kind's table is in the registry). Empty for "paper", which declares none.
  ControllerParamValues controller_params;
  FlightControllerGains gains;
  ForceControlParams force_control;
  SensorParams sensors;  ///< what the controllers are given of the true state
  References references;
  InitialState initial;
  Envelope envelope;
  MetricsParams metrics;
};

}  // namespace quadforce
