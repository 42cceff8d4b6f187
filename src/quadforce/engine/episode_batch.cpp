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

#include "quadforce/lanes/lanes4.hpp"
#include "quadforce/sim/controller_registry.hpp"
#include "quadforce/sim/paper_controller_params.hpp"
#include "quadforce/sim/references.hpp"
#include "quadforce/engine/advance.hpp"
#include "quadforce/engine/observers.hpp"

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

/// Lane `lane` of a mask (a bool for one episode) set to b.
template <class M>
void set_mask_lane(M& m, std::size_t lane, bool b) {
  if constexpr (std::is_same_v<M, bool>) {
    (void)lane;
    m = b;
  } else {
    m[lane] = b ? -1 : 0;
  }
}

// scatter_lane, zero_lane and copy_lane (lanes/lanes4.hpp), and their one-episode forms.
template <template <class> class S, class L>
void scatter_to_lane(S<L>& lanes, std::size_t lane, const S<double>& one) {
  if constexpr (kIsLanes<L>) {
    scatter_lane<S>(lanes, lane, one);
  } else {
    (void)lane;
    lanes = one;
  }
}
template <bool kLanes, class S>
void zero_the_lane(S& lanes, std::size_t lane) {
  if constexpr (kLanes) {
    zero_lane(lanes, lane);
  } else {
    (void)lane;
    lanes = S{};
  }
}
template <bool kLanes, class S>
void copy_the_lane(S& to, const S& from, std::size_t lane) {
  if constexpr (kLanes) {
    copy_lane(to, from, lane);
  } else {
    (void)lane;
    to = from;
  }
}

}  // namespace

struct EpisodeBatch::Engine {
  virtual ~Engine() = default;
  /// Slot i (an episode, or an idle lane of the last group) takes its episode's data anew.
  virtual void restart(std::size_t i) = 0;
  virtual void step(std::span<const double> actions, std::span<const std::uint8_t> hold) = 0;
};

template <class Sensors, class L, bool kLag, bool kCeiling, bool kTool>
struct EpisodeBatch::LaneEngine final : EpisodeBatch::Engine {
  static constexpr std::size_t kWidth = kLanesOf<L>;  // episodes per group
  static_assert(!kTool || !kIsLanes<L>, "lanes run tools at the centre of gravity only");
  /// The engine's loop: lanes with their contact branch fixed, or (kTool) one episode with the
  /// plant's tool, its branch chosen per call, as the Simulator runs it.
  using C = engine::Loop<Sensors, L, kLag,
                         kTool ? engine::ContactBranch::kPerCall
                               : (kCeiling ? engine::ContactBranch::kCeiling
                                           : engine::ContactBranch::kGeneral)>;

  /// Four episodes' numbers, lane i of each the episode of slot 4 g + i. Aligned for AVX:
  /// code compiled for the baseline gives Lanes4 16-byte alignment, and the AVX2 copy of the
  /// engine's functions, which assumes 32, would otherwise fault on half of the heap's groups.
  struct alignas(32) Group {
    engine::EpisodeModel<L> model;
    typename C::State state;
    ClosedLoopCoefficients<L> law;  // kForceSetpoint
    ClosedLoopMemory<L> memory{};
  };

  /// kRotorThrusts: the action is the command, lane by lane; a lane that does not run keeps
  /// its command.
  struct ThrustActions {
    static constexpr const char* kNonFiniteCause = "the action holds a non-finite rotor thrust";
    const Group& g;
    std::span<const double> actions;  // of the group's first episode on
    const std::array<bool, kWidth>& running;
    [[gnu::always_inline]] void update(const L&, const SensedState<L>&, engine::ReferenceSignals<L>&,
                                       double, L (&rotor)[4], ControllerOutput*) {
      for (std::size_t lane = 0; lane < kWidth; ++lane) {
        for (std::size_t j = 0; j < 4; ++j) {
          set_lane(rotor[j], lane,
                   running[lane] ? actions[lane * 4 + j] : lane_value(g.state.command[j], lane));
        }
      }
    }
  };

  /// kForceSetpoint: the paper's law with the action's f_d in place of the schedule's; its
  /// signals go to the episodes that run.
  struct ForceSetpoints {
    static constexpr const char* kNonFiniteCause = "the controller produced a non-finite rotor command";
    LaneEngine& e;
    Group& g;
    std::size_t first;  // the group's first episode
    std::span<const double> actions;
    const std::array<bool, kWidth>& running;
    [[gnu::always_inline]] void update(const L& t_s, const SensedState<L>& m,
                                       engine::ReferenceSignals<L>& r, double dt_s, L (&rotor)[4],
                                       ControllerOutput*) {
      for (std::size_t lane = 0; lane < kWidth; ++lane) {
        if (running[lane]) set_lane(r.force_N, lane, actions[lane]);
      }
      const ClosedLoopOutput<L> o =
          engine::paper_law_update(g.law, e.structure, g.memory, t_s, m, r, dt_s);
      for (int j = 0; j < 4; ++j) rotor[j] = o.flight.rotor_forces_N[j];
      for (std::size_t lane = 0; lane < kWidth; ++lane) {
        if (!running[lane]) continue;
        EpisodeSignals& sig = e.batch.episodes_[first + lane].signals;
        sig.z_c_m = lane_value(o.force.z_c_m, lane);
        sig.z_cmd_m = lane_value(o.force.z_cmd_m, lane);
        sig.force_control_engaged = lane_value(o.force.engaged, lane) != 0;
      }
    }
  };

  explicit LaneEngine(EpisodeBatch& b)
      : batch(b), groups((b.size() + kWidth - 1) / kWidth), references(groups.size() * kWidth) {
    if (const PaperController* c = b.episodes_[0].controller.get()) structure = c->structure();
    for (std::size_t i = 0; i < groups.size() * kWidth; ++i) restart(i);
  }

  void restart(std::size_t i) override { restart_slot(*this, i); }
  void step(std::span<const double> actions, std::span<const std::uint8_t> hold) override {
    step_groups(*this, actions, hold);
  }

  /// The episode of slot i: an idle lane of the last group repeats the group's first episode.
  std::size_t episode_of(std::size_t slot) const {
    return slot < batch.size() ? slot : slot - slot % kWidth;
  }

  /// Episode `i` (lane `lane` of g) at its current tick: its signals, from the measurement.
  [[gnu::always_inline]] void write_signals(Group& g, std::size_t lane, std::size_t i) {
    const typename C::State& st = g.state;
    const SensedState<L> m = Sensors::measure(engine::true_state<L>(st.x, st.truth));
    Episode& e = batch.episodes_[i];
    EpisodeSignals& s = e.signals;
    s.tick = static_cast<long long>(lane_value(st.tick, lane));
    const double t = lane_value(st.t_s, lane);
    ControllerInput& in = s.measured;
    in.t_s = t;
    engine::measured_input(m, lane, in);
    const ReferencesAt& r = references[i]->at(t);
    in.z_ref_m = r.flight.z_m;
    in.roll_ref_rad = r.flight.roll_rad;
    in.pitch_ref_rad = r.flight.pitch_rad;
    in.yaw_ref_rad = r.flight.yaw_rad;
    in.f_desired_N = r.force_N;
    for (std::size_t k = 0; k < 4; ++k) {
      s.command_N[k] = lane_value(st.command[k], lane);
      if constexpr (kLag) {
        s.rotor_thrust_N[k] = lane_value(st.x[13 + k], lane);
      } else {
        s.rotor_thrust_N[k] = lane_value(st.command[k], lane);
      }
    }
    s.penetration_m = lane_value(st.truth.contact.penetration_m, lane);
    s.saturated = lane_value(st.saturated, lane) != 0;
    if (batch.action_ == BatchAction::kRotorThrusts) s.z_cmd_m = in.z_ref_m;
  }

  static QUADFORCE_LANE_CLONES void restart_slot(LaneEngine& e, std::size_t slot) {
    Group& g = e.groups[slot / kWidth];
    typename C::State& st = g.state;
    const std::size_t lane = slot % kWidth;
    const std::size_t i = e.episode_of(slot);
    Episode& episode = e.batch.episodes_[i];
    const Simulator& sim = *episode.simulator;
    scatter_to_lane<PlantCoefficients>(g.model.plant, lane, sim.plant_.coefficients());
    scatter_to_lane<EnvelopeLimits>(g.model.envelope, lane, sim.envelope_);
    set_lane(g.model.last_tick, lane, double(sim.ticks_.physics_steps));
    if (episode.controller) {
      scatter_to_lane<ClosedLoopCoefficients>(g.law, lane, episode.controller->coefficients());
    }
    zero_the_lane<kIsLanes<L>>(g.memory, lane);  // ClosedLoopMemory<double>{} is all zeros
    zero_the_lane<kIsLanes<L>>(st, lane);
    const VehicleState x0 = sim.initial_state();
    const FlatState<double, kLag> flat = Plant::flatten<kLag>(x0);
    for (std::size_t k = 0; k < flat.size(); ++k) set_lane(st.x[k], lane, flat[k]);
    set_lane(st.t_s, lane, sim.time_of(0));
    st.yaw.restart_lane(lane, sim.scenario_.initial.attitude.yaw_rad);
    e.references[slot].emplace(sim.scenario_.references);
    // The sense stage of tick 0 for this lane alone: the other lanes keep their tick's.
    YawUnwrapper<L> yaw = st.yaw;
    const engine::TickTruth<L> truth = engine::sense<C>(g.model, st.x, yaw, sim.plant_);
    copy_the_lane<kIsLanes<L>>(st.truth, truth, lane);
    st.yaw.restart_lane(lane, lane_value(yaw.unwrapped(), lane));
    if (slot != i) return;
    EpisodeSignals& s = episode.signals;
    s = EpisodeSignals{};
    episode.cause.clear();
    e.write_signals(g, lane, i);
    try {
      sim.check_envelope(x0, s.measured.t_s);
    } catch (const SimulationDiverged& d) {
      s.end = EpisodeEnd::kDiverged;
      episode.cause = d.cause();
    }
  }

  static QUADFORCE_LANE_CLONES void step_groups(LaneEngine& e, std::span<const double> actions,
                                                std::span<const std::uint8_t> hold) {
    EpisodeBatch& b = e.batch;
    const std::size_t n = b.size();
    const std::size_t width = action_size(b.action_);
    for (std::size_t gi = 0; gi < e.groups.size(); ++gi) {
      Group& g = e.groups[gi];
      const std::size_t first = gi * kWidth;
      typename C::Lanes lanes;
      lanes.n = kWidth;
      std::array<bool, kWidth> held{};  // running, but held where they are this step
      bool any_running = false, any_held = false;
      for (std::size_t lane = 0; lane < kWidth; ++lane) {
        const std::size_t i = first + lane;
        const bool runs = i < n && b.episodes_[i].signals.end == EpisodeEnd::kRunning;
        held[lane] = runs && !hold.empty() && hold[i] != 0;
        lanes.running[lane] = runs && !held[lane];
        lanes.simulator[lane] = b.episodes_[e.episode_of(i)].simulator.get();
        lanes.references[lane] = &*e.references[i];
        any_running = any_running || lanes.running[lane];
        any_held = any_held || held[lane];
      }
      if (!any_running) continue;
      // The group advances as a whole: held lanes get their numbers back afterwards.
      std::optional<Group> before;
      if (any_held) before.emplace(g);
      const std::array<bool, kWidth> running = lanes.running;  // this step's, for the actions
      // Lane `lane` ends: its signals stay as they are at this tick.
      const auto on_end = [&](std::size_t lane, engine::LaneEnd how, const SimulationDiverged* d,
                            long long) {
        Episode& episode = b.episodes_[first + lane];
        e.write_signals(g, lane, first + lane);
        episode.signals.end = how == engine::LaneEnd::kDuration ? EpisodeEnd::kDuration
                                                                : EpisodeEnd::kDiverged;
        episode.cause = d != nullptr ? d->cause() : std::string();
      };
      engine::NoObserver none;
      const std::span<const double> group_actions =
          actions.subspan(first * width, std::min(kWidth, n - first) * width);
      if (b.action_ == BatchAction::kRotorThrusts) {
        ThrustActions control{g, group_actions, running};
        engine::advance<C, true>(g.model, g.state, lanes, control, none, on_end);
      } else {
        ForceSetpoints control{e, g, first, group_actions, running};
        engine::advance<C, true>(g.model, g.state, lanes, control, none, on_end);
      }
      for (std::size_t lane = 0; lane < kWidth; ++lane) {
        if (lanes.running[lane]) e.write_signals(g, lane, first + lane);
        if (held[lane]) copy_the_lane<kIsLanes<L>>(g, *before, lane);
      }
    }
  }

  EpisodeBatch& batch;
  ClosedLoopStructure structure;
  std::vector<Group> groups;
  std::vector<std::optional<ReferenceTracker>> references;  // per slot, into its scenario
};

EpisodeBatch::EpisodeBatch(std::span<const Scenario> scenarios, BatchAction action)
    : action_(action) {
  if (scenarios.empty()) throw std::invalid_argument("EpisodeBatch: needs at least one episode");
  tool_engine_ = scenarios.size() == 1 && !Plant(scenarios[0].plant).tool_at_cg();
  episodes_.reserve(scenarios.size());
  for (std::size_t i = 0; i < scenarios.size(); ++i) episodes_.push_back(make_episode(i, scenarios[i]));
  const Simulator& first = *episodes_[0].simulator;
  control_every_ = first.ticks_.control_every;
  with_sensor_model(first.scenario_.sensors.model, [&]<class Sensors>() {
    const auto make = [&]<bool kLag>() -> std::unique_ptr<Engine> {
      if (tool_engine_) return std::make_unique<LaneEngine<Sensors, double, kLag, false, true>>(*this);
      if (first.plant_.ceiling()) {
        return std::make_unique<LaneEngine<Sensors, Lanes4, kLag, true, false>>(*this);
      }
      return std::make_unique<LaneEngine<Sensors, Lanes4, kLag, false, false>>(*this);
    };
    engine_ = first.plant_.has_lag() ? make.template operator()<true>()
                                     : make.template operator()<false>();
  });
}

EpisodeBatch::~EpisodeBatch() = default;

std::string EpisodeBatch::misfit(const Scenario& scenario, const Simulator& simulator) const {
  if (!simulator.plant_.tool_at_cg() && !tool_engine_) {
    return "vehicle.tool_offset: the lanes of a batch of several episodes run tools at the "
           "centre of gravity only (a batch of one episode, such as quadforce.Simulator, runs "
           "any tool; so does quadforce.run(scenario, controller=...))";
  }
  if (action_ == BatchAction::kForceSetpoint && scenario.controller_kind != kPaperControllerKind) {
    return text("controller.kind: force-setpoint actions drive the paper controller, got '",
                scenario.controller_kind, "'");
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
    return "environment.surface: a ceiling in some episodes of the batch and another surface in "
           "others";
  }
  if (scenario.sensors.model != a.sensors.model) {
    return "sensors.model: differs from the batch's";
  }
  if (action_ == BatchAction::kForceSetpoint && !(simulator.structure_ == first.structure_)) {
    return "force_control.mode, force_control.engage.mode and controller.derivative must be the "
           "same in every episode of the batch";
  }
  return {};
}

void EpisodeBatch::reset(std::size_t i) { engine_->restart(i); }

void EpisodeBatch::reset(std::size_t i, const Scenario& scenario) {
  episodes_[i] = make_episode(i, scenario);
  engine_->restart(i);
}

EpisodeBatch::Episode EpisodeBatch::make_episode(std::size_t i, const Scenario& scenario) const {
  Episode e;
  e.simulator = std::make_unique<const Simulator>(scenario);
  if (const std::string why = misfit(scenario, *e.simulator); !why.empty()) {
    throw std::invalid_argument(text("episode ", i, " (scenario ", scenario.name, "): ", why));
  }
  if (action_ == BatchAction::kForceSetpoint) {
    e.controller = std::make_unique<const PaperController>(paper_controller_params(scenario));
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

const Scenario& EpisodeBatch::scenario(std::size_t i) const {
  return episodes_[i].simulator->scenario_;
}

}  // namespace quadforce
