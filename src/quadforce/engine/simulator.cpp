#include "quadforce/engine/simulator.hpp"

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

RunSummary Simulator::run(Controller& controller, SampleSink* sink) const {
  BatchRunResult result = simulate(controller, sink);
  if (result.diverged) throw *result.diverged;
  return result.summary;
}

BatchRunResult Simulator::simulate(Controller& controller, SampleSink* sink) const {
  controller.reset();
  BatchRunResult result;
  run_one(*this, controller, sink, result);
  return result;
}

bool Simulator::batches_with(const Simulator& other) const {
  const Scenario& a = scenario_;
  const Scenario& b = other.scenario_;
  return a.time.physics_dt_s == b.time.physics_dt_s &&
         a.time.control_dt_s == b.time.control_dt_s &&
         ticks_.physics_steps == other.ticks_.physics_steps &&
         plant_.tool_at_cg() && other.plant_.tool_at_cg() &&  // the contact lanes implement
         plant_.has_lag() == other.plant_.has_lag() &&
         a.controller_kind == b.controller_kind &&
         a.sensors == b.sensors;
}

}  // namespace quadforce
