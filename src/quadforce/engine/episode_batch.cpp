// EpisodeBatch (engine/episode_batch.hpp): the batch's bookkeeping, and its engine, the tick
// pipeline's stages (engine/advance.hpp) on groups of four episodes in SIMD lanes, driven
// one control period per step. The stages are the pipeline's own templates called in the
// pipeline's order, so that each lane gives the bits of its episode run alone; what differs
// is who holds the loop: the caller, between steps. The engine's functions are compiled once
// per instruction set (QUADFORCE_LANE_CLONES) and hand Lanes4 values to each other through
// memory only.
#include "quadforce/engine/episode_batch.hpp"

#include <array>
#include <optional>
#include <type_traits>
#include <sstream>
#include <stdexcept>

#include "quadforce/engine/batch_engine.hpp"
#include "quadforce/engine/compiled_law.hpp"

namespace quadforce {
namespace {

/// The text of its arguments, numbers in full precision (messages: the core has no fmt).
template <class... A>
std::string text(const A&... parts) {
  std::ostringstream s;
  s.precision(17);
  (s << ... << parts);
  return s.str();
}

}  // namespace

EpisodeBatch::EpisodeBatch(std::span<const Scenario> scenarios, BatchAction action,
                           const CompiledLaw* law)
    : action_(action), law_(law) {
  if (scenarios.empty()) throw std::invalid_argument("EpisodeBatch: needs at least one episode");
  if (action == BatchAction::kForceSetpoint && (law == nullptr || !law->takes_force_setpoint())) {
    throw std::invalid_argument(text(
        "episode 0 (scenario ", scenarios[0].name, "): controller.kind: force-setpoint actions "
        "drive a kind whose law the engine compiles  and takes a force set-point; '",
        scenarios[0].controller_kind, "' has none"));
  }
  tool_engine_ = scenarios.size() == 1 && !Plant(scenarios[0].plant).tool_at_cg();
  episodes_.reserve(scenarios.size());
  for (std::size_t i = 0; i < scenarios.size(); ++i) episodes_.push_back(make_episode(i, scenarios[i]));
  control_every_ = episodes_[0].simulator->ticks().control_every;
  engine_ = action == BatchAction::kForceSetpoint ? law->force_setpoint_engine(*this)
                                                  : engine::make_batch_engine<engine::NoLaw>(*this);
}

EpisodeBatch::~EpisodeBatch() = default;

std::string EpisodeBatch::misfit(const Scenario& scenario, const Simulator& simulator) const {
  if (!simulator.plant_.tool_at_cg() && !tool_engine_) {
    return "vehicle.tool_offset: the lanes of a batch of several episodes run tools at the "
           "centre of gravity only (a batch of one episode, such as quadforce.Simulator, runs "
           "any tool; so does quadforce.run(scenario, controller=...))";
  }
  if (action_ == BatchAction::kForceSetpoint && scenario.controller_kind != law_->kind()) {
    return text("controller.kind: force-setpoint actions drive the ", law_->kind(),
                " controller, got '", scenario.controller_kind, "'");
  }
  if (episodes_.empty()) return {};  // the first episode sets what the others must match
  const Simulator& first = *episodes_[0].simulator;
  const Scenario& a = first.scenario_;
  if (scenario.time.physics_dt_s != a.time.physics_dt_s) {
    return text("physics_dt: ", scenario.time.physics_dt_s, " s, but the batch's is ",
                a.time.physics_dt_s, " s");
  }
  if (scenario.time.control_dt_s != a.time.control_dt_s) {
    return text("control_dt: ", scenario.time.control_dt_s, " s, but the batch's is ",
                a.time.control_dt_s, " s");
  }
  if (simulator.plant_.has_lag() != first.plant_.has_lag()) {
    return "vehicle.rotor.time_constant: motor lag is on in some episodes of the batch and off in "
           "others";
  }
  if (simulator.plant_.ceiling() != first.plant_.ceiling()) {
    return "environment.surface: a frictionless ceiling of the linear normal law in some "
           "episodes of the batch and another surface, law or friction in others";
  }
  if (!(scenario.sensors == a.sensors)) {
    return "sensors: the model or its parameters differ from the batch's";
  }
  if (action_ == BatchAction::kForceSetpoint && !law_->same_branches(scenario, a)) {
    return "force_control.mode, force_control.engage.mode and controller.derivative must be the "
           "same in every episode of the batch";
  }
  return {};
}

void EpisodeBatch::reset(std::size_t i) { engine_->restart(i); }

void EpisodeBatch::record(std::size_t i, SampleSink* sink) {
  if (i >= size()) {
    throw std::invalid_argument(text("EpisodeBatch::record: episode ", i, " of ", size()));
  }
  recorded_ = sink != nullptr ? i : kNotRecorded;
  recording_sink_ = sink;
}

void EpisodeBatch::reset(std::size_t i, const Scenario& scenario) {
  Episode e = make_episode(i, scenario);
  engine_->load(i, e.simulator->scenario());  // may throw: episode i unchanged then
  episodes_[i] = std::move(e);
  engine_->restart(i);
}

EpisodeBatch::Episode EpisodeBatch::make_episode(std::size_t i, const Scenario& scenario) const {
  Episode e;
  e.simulator = std::make_unique<const Simulator>(scenario);
  if (const std::string why = misfit(scenario, *e.simulator); !why.empty()) {
    throw std::invalid_argument(text("episode ", i, " (scenario ", scenario.name, "): ", why));
  }
  return e;
}

void EpisodeBatch::step(std::span<const double> actions, std::span<const std::uint8_t> hold) {
  if (!hold.empty() && hold.size() != size()) {
    throw std::invalid_argument(text("EpisodeBatch::step: ", hold.size(), " hold flags for ",
                                     size(), " episodes"));
  }
  if (actions.size() != size() * action_size(action_)) {
    throw std::invalid_argument(text("EpisodeBatch::step: ", actions.size(),
                                     " action values, expected ", size() * action_size(action_),
                                     " (", action_size(action_), " per episode)"));
  }
  engine_->step(actions, hold);
}

const EpisodeSignals& EpisodeBatch::signals(std::size_t i) const {
  const Episode& e = episodes_[i];
  if (!e.signals_current) engine_->write_signals(i);
  return e.signals;
}

void EpisodeBatch::observe(std::span<double> rows, std::span<double> rewards) const {
  if (rows.size() != size() * kObservationSize || (!rewards.empty() && rewards.size() != size())) {
    throw std::invalid_argument(text("EpisodeBatch::observe: ", rows.size(), " row values and ",
                                     rewards.size(), " rewards for ", size(), " episodes (",
                                     kObservationSize, " values per row)"));
  }
  engine_->observe(rows, rewards);
}

void observation_row(const EpisodeSignals& s, double* o) {
  const ControllerInput& m = s.measured;
  o[0] = m.t_s;
  for (int k = 0; k < 3; ++k) {
    o[1 + k] = m.p_W_m[k];
    o[4 + k] = m.v_W_m_s[k];
    o[10 + k] = m.w_B_rad_s[k];
  }
  o[7] = m.roll_rad;
  o[8] = m.pitch_rad;
  o[9] = m.yaw_rad;
  for (int k = 0; k < 4; ++k) o[13 + k] = s.rotor_thrust_N[k];
  o[17] = m.f_contact_N;
  o[18] = m.f_desired_N;
  o[19] = m.z_ref_m;
  o[20] = m.yaw_ref_rad;
}

const Scenario& EpisodeBatch::scenario(std::size_t i) const {
  return episodes_[i].simulator->scenario_;
}

}  // namespace quadforce
