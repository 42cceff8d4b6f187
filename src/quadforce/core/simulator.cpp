#include "quadforce/core/simulator.hpp"

#include "quadforce/core/batch_plant.hpp"
#include "quadforce/core/episode_parts.hpp"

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

}  // namespace

SimulationDiverged::SimulationDiverged(double t_s, const std::string& cause)
    : std::runtime_error(describe(t_s, cause)), time_s_(t_s), cause_(cause) {}

Simulator::Simulator(const Scenario& scenario)
    : scenario_(scenario),
      plant_(scenario.plant),
      ticks_(tick_plan(scenario.time)),
      envelope_{scenario.envelope.max_distance_m * scenario.envelope.max_distance_m,
                scenario.envelope.max_speed_m_s * scenario.envelope.max_speed_m_s,
                scenario.envelope.max_body_rate_rad_s * scenario.envelope.max_body_rate_rad_s,
                std::cos(scenario.envelope.max_tilt_rad)},
      ticks_per_second_(double(whole_ratio(1.0, scenario.time.physics_dt_s))) {}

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
  if (!episode::inside_envelope(envelope_, episode::view_of(x))) throw_diverged(x, t_s);
}

void Simulator::throw_diverged(const VehicleState& x, double t_s) const {
  // The same tests as inside_envelope, in its order, to name the first that fails.
  const Envelope& e = scenario_.envelope;
  const episode::StateView<double> v = episode::view_of(x);
  if (!episode::is_finite(v)) throw SimulationDiverged(t_s, "the state is no longer finite");
  if (!(episode::squared_norm3(v.p_W_m) <= envelope_.max_distance_squared_m2)) {
    throw SimulationDiverged(t_s, exceeded("distance from the origin", x.p_W_m.norm(), "m",
                                           "max_distance", e.max_distance_m));
  }
  if (!(episode::squared_norm3(v.v_W_m_s) <= envelope_.max_speed_squared_m2_s2)) {
    throw SimulationDiverged(
        t_s, exceeded("speed", x.v_W_m_s.norm(), "m/s", "max_speed", e.max_speed_m_s));
  }
  if (!(episode::squared_norm3(v.w_B_rad_s) <= envelope_.max_body_rate_squared_rad2_s2)) {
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
    const Vec4& q = x_.q_WB.coeffs();
    const RotationEntries<double> R = rotation_entries(q[0], q[1], q[2], q[3]);
    const EulerAngles<double> euler = euler_from_entries(R);
    s.euler = {euler.roll_rad, euler.pitch_rad, yaw_.update(euler.yaw_rad)};
    s.contact = sim_.plant_.contact(x_, Vec3(R.r20, R.r21, R.r22));
    s.f_measured_N = s.contact.normal_force_N;  // ideal force sensor

    if (k == next_control_) {
      next_control_ += sim_.ticks_.control_every;
      ControlInputs in;
      in.t_s = s.t_s;
      in.flight.z_m = x_.p_W_m.z();
      in.flight.z_rate_m_s = x_.v_W_m_s.z();
      in.flight.euler = s.euler;
      const Vec3& w = x_.w_B_rad_s;
      const EulerRates<double> rates =
          euler_rates_from_row(R.r20, R.r21, R.r22, w.x(), w.y(), w.z());
      in.flight.euler_rates_rad_s = Vec3(rates.roll_rad_s, rates.pitch_rad_s, rates.yaw_rad_s);
      in.flight.cos_roll_cos_pitch = R.r22;
      in.f_measured_N = s.f_measured_N;
      commander_.update(in, sim_.scenario_.time.control_dt_s, s.control);
      if (!s.control.rotor_command_N.allFinite()) {
        throw SimulationDiverged(s.t_s, "the controller produced a non-finite rotor command");
      }
      command_ = sim_.plant_.saturate(s.control.rotor_command_N);
      // Without lag the command acts at once; with lag the motors start at the first command.
      if (!sim_.plant_.has_lag() || k == 0) x_.rotor_thrust_N = command_;
    }
    metrics_.add({s.t_s, s.contact.normal_force_N, s.control.f_desired_N, s.contact.penetration_m,
                  episode::cos_tilt_of(q.data()), s.control.scheduled.yaw_rad, s.euler.yaw_rad,
                  x_.p_W_m.z()});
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
  episode::YawUnwrapper<double> yaw_;
  episode::MetricsAccumulator metrics_;
  Sample s_;
  double t_s_ = 0.0;  ///< time of the next tick (s): time_of(0), then set by advance
  Vec4 command_ = Vec4::Zero();
  // Counters, not k % every: an integer division per tick is not free.
  long long next_control_ = 0;
  long long next_output_ = 0;
};

RunSummary Simulator::run(Commander& commander, SampleSink* sink) const {
  // A closed loop without output runs the loop that batches run (simulator_lanes.cpp) on one
  // episode: the same bits, with the state and controller memory in registers from tick to
  // tick rather than in this Episode's objects.
  if (auto* closed_loop = dynamic_cast<ClosedLoopCommander*>(&commander);
      closed_loop != nullptr && sink == nullptr && plant_.tool_at_cg()) {
    commander.reset();
    BatchRunResult result;
    if (plant_.has_lag()) {
      run_alone<true>(*this, *closed_loop, result);
    } else {
      run_alone<false>(*this, *closed_loop, result);
    }
    if (result.diverged) throw *result.diverged;
    return result.summary;
  }
  const double dt = scenario_.time.physics_dt_s;
  Episode e(*this, commander, sink);
  for (long long k = 0;; ++k) {
    if (e.tick(k)) break;
    e.advance(plant_.rk4_step(e.state(), e.command(), dt), k);
  }
  return e.finish();
}

bool Simulator::batches_with(const Simulator& other) const {
  const Scenario& a = scenario_;
  const Scenario& b = other.scenario_;
  return a.time.physics_dt_s == b.time.physics_dt_s &&
         a.time.control_dt_s == b.time.control_dt_s &&
         ticks_.physics_steps == other.ticks_.physics_steps &&
         BatchPlant::compatible(plant_, other.plant_) &&
         closed_loop_structure(a) == closed_loop_structure(b);
}

std::vector<BatchRunResult> Simulator::run_batch(std::span<const Simulator* const> simulations,
                                                 std::span<ClosedLoopCommander* const> commanders) {
  const std::size_t n = simulations.size();
  if (n == 0 || n > kLaneCount || commanders.size() != n) {
    throw std::invalid_argument(
        "Simulator::run_batch: needs 1 to 4 simulations, one commander each");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!simulations[0]->batches_with(*simulations[i]) ||
        !(commanders[i]->structure() == commanders[0]->structure())) {
      throw std::invalid_argument("Simulator::run_batch: simulations that cannot share a batch");
    }
  }
  std::vector<BatchRunResult> results(n);
  if (simulations[0]->plant_.has_lag()) {  // the same in every lane (batches_with)
    run_lanes<true>(simulations, commanders, results);
  } else {
    run_lanes<false>(simulations, commanders, results);
  }
  return results;
}

}  // namespace quadforce
