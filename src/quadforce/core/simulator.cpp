#include "quadforce/core/simulator.hpp"

#include "quadforce/core/batch_plant.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace quadforce {
namespace {

std::string describe(double t_s, const std::string& cause) {
  std::ostringstream s;
  s.precision(9);
  s << "simulation diverged at t = " << t_s << " s: " << cause;
  return s.str();
}

std::string exceeded(const char* what, double value, const char* unit, const char* limit_name,
                     double limit) {
  std::ostringstream s;
  s << what << " " << value << " " << unit << " exceeds envelope." << limit_name << " = "
    << limit << " " << unit;
  return s.str();
}

/// One test for all 17 numbers: a sum times zero is 0 for finite terms and NaN otherwise.
bool all_finite(const VehicleState& x) {
  const double all = x.p_W_m.sum() + x.v_W_m_s.sum() + x.q_WB.coeffs().sum() +
                     x.w_B_rad_s.sum() + x.rotor_thrust_N.sum();
  return all * 0.0 == 0.0;
}

/// Keeps yaw continuous across the +-pi cut of atan2.
class YawUnwrapper {
 public:
  explicit YawUnwrapper(double initial_yaw_rad) : unwrapped_(initial_yaw_rad) {}
  double update(double yaw_rad) {
    unwrapped_ += wrap_angle(yaw_rad - unwrapped_);
    return unwrapped_;
  }

 private:
  double unwrapped_;
};

/// Running metrics over every physics tick.
class MetricsAccumulator {
 public:
  MetricsAccumulator(double duration_s) : final_window_start_s_(duration_s - 1.0) {}

  /// The tick's sample, whose state the caller leaves unfilled when nothing records it: x.
  void add(const Sample& s, const VehicleState& x) {
    const double f = s.contact.normal_force_N;
    const double f_d = s.control.f_desired_N;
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
    summary_.max_penetration_m = std::max(summary_.max_penetration_m, s.contact.penetration_m);
    // The angle itself is taken once, at the end.
    min_cos_tilt_ = std::min(min_cos_tilt_, cos_tilt(x.q_WB));
    // Wrapped like the yaw controller's error: a reference a full turn away is no error.
    const double yaw_error = wrap_angle(s.control.scheduled.yaw_rad - s.euler.yaw_rad);
    yaw_square_sum_ += yaw_error * yaw_error;
    ++count_;
    summary_.final_z_m = x.p_W_m.z();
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

}  // namespace

SimulationDiverged::SimulationDiverged(double t_s, const std::string& cause)
    : std::runtime_error(describe(t_s, cause)), time_s_(t_s), cause_(cause) {}

Simulator::Simulator(const Scenario& scenario)
    : scenario_(scenario),
      plant_(scenario.plant),
      ticks_(tick_plan(scenario.time)),
      cos_max_tilt_(std::cos(scenario.envelope.max_tilt_rad)),
      max_distance_squared_(scenario.envelope.max_distance_m * scenario.envelope.max_distance_m),
      max_speed_squared_(scenario.envelope.max_speed_m_s * scenario.envelope.max_speed_m_s),
      max_body_rate_squared_(scenario.envelope.max_body_rate_rad_s *
                             scenario.envelope.max_body_rate_rad_s),
      ticks_per_second_(double(whole_ratio(1.0, scenario.time.physics_dt_s))) {}

double Simulator::time_of(long long k) const {
  return ticks_per_second_ > 0.0 ? double(k) / ticks_per_second_
                                 : double(k) * scenario_.time.physics_dt_s;
}

VehicleState Simulator::initial_state() const {
  const InitialState& init = scenario_.initial;
  VehicleState x;
  x.p_W_m = init.position_W_m;
  x.v_W_m_s = init.velocity_W_m_s;
  x.q_WB = quaternion_from_euler(init.attitude);
  x.w_B_rad_s = init.body_rates_B_rad_s;
  return x;
}

void Simulator::check_envelope(const VehicleState& x, double t_s) const {
  // Squared norms against squared limits: no square root on the usual path.
  if (all_finite(x) && x.p_W_m.squaredNorm() <= max_distance_squared_ &&
      x.v_W_m_s.squaredNorm() <= max_speed_squared_ &&
      x.w_B_rad_s.squaredNorm() <= max_body_rate_squared_ && cos_tilt(x.q_WB) >= cos_max_tilt_) {
    return;
  }
  throw_diverged(x, t_s);
}

void Simulator::throw_diverged(const VehicleState& x, double t_s) const {
  const Envelope& e = scenario_.envelope;
  if (!all_finite(x)) throw SimulationDiverged(t_s, "the state is no longer finite");
  if (x.p_W_m.squaredNorm() > max_distance_squared_) {
    throw SimulationDiverged(t_s, exceeded("distance from the origin", x.p_W_m.norm(), "m",
                                           "max_distance", e.max_distance_m));
  }
  if (x.v_W_m_s.squaredNorm() > max_speed_squared_) {
    throw SimulationDiverged(
        t_s, exceeded("speed", x.v_W_m_s.norm(), "m/s", "max_speed", e.max_speed_m_s));
  }
  if (x.w_B_rad_s.squaredNorm() > max_body_rate_squared_) {
    throw SimulationDiverged(t_s, exceeded("body rate", x.w_B_rad_s.norm(), "rad/s",
                                           "max_body_rate", e.max_body_rate_rad_s));
  }
  throw SimulationDiverged(t_s, exceeded("tilt", tilt_angle(x.q_WB.toRotationMatrix()), "rad",
                                         "max_tilt", e.max_tilt_rad));
}

/// Everything one run carries from tick to tick. tick(k) does a tick's work up to the physics
/// step (measurements, control, metrics, output); the caller then integrates and calls
/// advance. Throws SimulationDiverged.
class Simulator::Episode {
 public:
  Episode(const Simulator& sim, Commander& commander, SampleSink* sink)
      : sim_(sim),
        commander_(commander),
        sink_(sink),
        yaw_(sim.scenario_.initial.attitude.yaw_rad),
        metrics_(sim.scenario_.time.duration_s) {
    commander_.reset();
    x_ = sim.initial_state();
    sim.check_envelope(x_, 0.0);
  }

  /// Tick k's work before its physics step; true once k is the last tick (no step follows).
  bool tick(long long k) {
    Sample& s = s_;
    s.t_s = t_s_;
    const Mat3 R_WB = x_.q_WB.toRotationMatrix();
    s.euler = euler_from_rotation(R_WB);
    s.euler.yaw_rad = yaw_.update(s.euler.yaw_rad);
    s.contact = sim_.plant_.contact(x_, R_WB.row(2).transpose());
    s.f_measured_N = s.contact.normal_force_N;  // ideal force sensor

    if (k == next_control_) {
      next_control_ += sim_.ticks_.control_every;
      ControlInputs in;
      in.t_s = s.t_s;
      in.flight.z_m = x_.p_W_m.z();
      in.flight.z_rate_m_s = x_.v_W_m_s.z();
      in.flight.euler = s.euler;
      in.flight.euler_rates_rad_s = euler_rates_from_body_rates(R_WB, x_.w_B_rad_s);
      in.flight.cos_roll_cos_pitch = R_WB(2, 2);
      in.f_measured_N = s.f_measured_N;
      commander_.update(in, sim_.scenario_.time.control_dt_s, s.control);
      if (!s.control.rotor_command_N.allFinite()) {
        throw SimulationDiverged(s.t_s, "the controller produced a non-finite rotor command");
      }
      command_ = sim_.plant_.saturate(s.control.rotor_command_N);
      // Without lag the command acts at once; with lag the motors start at the first command.
      if (!sim_.plant_.has_lag() || k == 0) x_.rotor_thrust_N = command_;
    }
    metrics_.add(s, x_);
    if (sink_ != nullptr && k == next_output_) {
      next_output_ += sim_.ticks_.output_every;
      s.state = x_;  // only a recorded sample needs its copy
      sink_->on_sample(s);
    }
    return k == sim_.ticks_.physics_steps;
  }

  /// The state after tick k's physics step.
  void advance(const VehicleState& next, long long k) {
    x_ = next;
    t_s_ = sim_.time_of(k + 1);
    sim_.check_envelope(x_, t_s_);
  }

  const VehicleState& state() const { return x_; }
  const Vec4& command() const { return command_; }
  RunSummary finish() { return metrics_.finish(sim_.ticks_.physics_steps); }

 private:
  const Simulator& sim_;
  Commander& commander_;
  SampleSink* sink_;
  VehicleState x_;
  YawUnwrapper yaw_;
  MetricsAccumulator metrics_;
  Sample s_;
  double t_s_ = 0.0;  ///< time of the next tick (s): time_of(0), then set by advance
  Vec4 command_ = Vec4::Zero();
  // Counters, not k % every: an integer division per tick is not free.
  long long next_control_ = 0;
  long long next_output_ = 0;
};

RunSummary Simulator::run(Commander& commander, SampleSink* sink) const {
  const double dt = scenario_.time.physics_dt_s;
  Episode e(*this, commander, sink);
  for (long long k = 0;; ++k) {
    if (e.tick(k)) break;
    e.advance(plant_.rk4_step(e.state(), e.command(), dt), k);
  }
  return e.finish();
}

bool Simulator::batches_with(const Simulator& other) const {
  return scenario_.time.physics_dt_s == other.scenario_.time.physics_dt_s &&
         ticks_.physics_steps == other.ticks_.physics_steps &&
         BatchPlant::compatible(plant_, other.plant_);
}

std::vector<BatchRunResult> Simulator::run_batch(std::span<const Simulator* const> simulations,
                                                 std::span<Commander* const> commanders) {
  const std::size_t n = simulations.size();
  if (n == 0 || n > kLaneCount || commanders.size() != n) {
    throw std::invalid_argument(
        "Simulator::run_batch: needs 1 to 4 simulations, one commander each");
  }
  const Simulator& first = *simulations[0];
  std::vector<const Plant*> plants;
  for (const Simulator* sim : simulations) {
    if (!first.batches_with(*sim)) {
      throw std::invalid_argument("Simulator::run_batch: simulations that cannot share a batch");
    }
    plants.push_back(&sim->plant_);
  }
  const BatchPlant batch(plants);
  const double dt = first.scenario_.time.physics_dt_s;

  std::vector<BatchRunResult> results(n);
  std::array<std::optional<Episode>, kLaneCount> lanes;
  const auto stop = [&](std::size_t i, const SimulationDiverged& d) {
    results[i].diverged = d;
    lanes[i].reset();
  };
  for (std::size_t i = 0; i < n; ++i) {
    try {
      lanes[i].emplace(*simulations[i], *commanders[i], nullptr);
    } catch (const SimulationDiverged& d) {
      stop(i, d);
    }
  }

  std::array<VehicleState, kLaneCount> x;
  std::array<Vec4, kLaneCount> command;
  for (long long k = 0;; ++k) {
    bool last = false;
    std::size_t live = kLaneCount;  // a running lane; stopped lanes integrate a copy of it
    for (std::size_t i = 0; i < n; ++i) {
      if (!lanes[i]) continue;
      try {
        last = lanes[i]->tick(k);  // the same in every lane: they have the same step count
        live = i;
      } catch (const SimulationDiverged& d) {
        stop(i, d);
      }
    }
    if (live == kLaneCount || last) break;
    for (std::size_t i = 0; i < kLaneCount; ++i) {
      const Episode& e = *lanes[i < n && lanes[i] ? i : live];
      x[i] = e.state();
      command[i] = e.command();
    }
    batch.rk4_step(x, command, dt);
    for (std::size_t i = 0; i < n; ++i) {
      if (!lanes[i]) continue;
      try {
        lanes[i]->advance(x[i], k);
      } catch (const SimulationDiverged& d) {
        stop(i, d);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (lanes[i]) results[i].summary = lanes[i]->finish();
  }
  return results;
}

}  // namespace quadforce
