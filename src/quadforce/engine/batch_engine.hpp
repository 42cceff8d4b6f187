// EpisodeBatch's engine (engine/episode_batch.hpp): the engine's tick (engine/advance.hpp) on
// groups of four episodes in SIMD lanes, driven one control period per step: advance() to the
// next control tick, then the episodes' signals. The stages are the tick's own, in its order,
// so that each lane gives the bits of its episode run alone; what differs from a whole run is
// who holds the loop: the caller, between steps. Private: engine/episode_batch.cpp instantiates
// it for rotor-thrust actions, a compiled law (engine/compiled_law_of.hpp) for force
// set-points, each function once per instruction set (QUADFORCE_LANE_CLONES); they hand Lanes4
// values to each other through memory only.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "quadforce/engine/advance.hpp"
#include "quadforce/engine/episode_batch.hpp"
#include "quadforce/engine/observers.hpp"
#include "quadforce/lanes/lanes4.hpp"

namespace quadforce::engine {

/// What EpisodeBatch asks of its engine.
class BatchEngine {
 public:
  virtual ~BatchEngine() = default;
  /// Episode i's law numbers from `scenario` (before restart; throws std::invalid_argument
  /// when they cannot be made, episode i unchanged).
  virtual void load(std::size_t i, const Scenario& scenario) = 0;
  /// Slot i (an episode, or an idle lane of the last group) takes its episode's data anew.
  virtual void restart(std::size_t i) = 0;
  virtual void step(std::span<const double> actions, std::span<const std::uint8_t> hold) = 0;
  /// Episode i's signals out of its lane (it runs, and a step left them there).
  virtual void write_signals(std::size_t i) = 0;
  /// EpisodeBatch::observe.
  virtual void observe(std::span<double> rows, std::span<double> rewards) = 0;
};

/// No law: the action is the rotor thrusts.
struct NoLaw {
  template <class T>
  struct Coefficients {};
  template <class T>
  struct Memory {};
  struct Structure {};
  static Coefficients<double> coefficients(const Scenario&) { return {}; }
  static Structure structure(const Scenario&) { return {}; }
};

namespace batch_lanes {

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


}  // namespace batch_lanes
using namespace batch_lanes;

/// L = Lanes4: four episodes per group; L = double with kTool: the one episode of a batch
/// whose tool is away from the centre of gravity (the Simulator's one-episode loop). Law: a
/// compiled law (engine/compiled_law_of.hpp) driven by force set-points, or NoLaw (the action
/// is the rotor thrusts).
template <class Sensors, class L, bool kLag, bool kCeiling, bool kTool, class Law>
struct LaneEngine final : BatchEngine {
  static constexpr std::size_t kWidth = kLanesOf<L>;  // episodes per group
  static_assert(!kTool || !kIsLanes<L>, "lanes run tools at the centre of gravity only");
  static constexpr bool kNoLaw = std::is_same_v<Law, NoLaw>;  // rotor-thrust actions
  /// The engine's loop: lanes with their contact branch fixed, or (kTool) one episode with the
  /// plant's tool, its branch chosen per call, as the Simulator runs it.
  using C = Loop<Sensors, L, kLag,
                         kTool ? ContactBranch::kPerCall
                               : (kCeiling ? ContactBranch::kCeiling
                                           : ContactBranch::kGeneral)>;

  /// Four episodes' numbers, lane i of each the episode of slot 4 g + i. Aligned for AVX:
  /// code compiled for the baseline gives Lanes4 16-byte alignment, and the AVX2 copy of the
  /// engine's functions, which assumes 32, would otherwise fault on half of the heap's groups.
  struct alignas(32) Group {
    EpisodeModel<L> model;
    typename C::State state;
    [[no_unique_address]] typename Law::template Coefficients<L> law;
    [[no_unique_address]] typename Law::template Memory<L> memory{};
    episode::LaneMetrics<L> metrics;  ///< the run's metrics, every tick's part
  };

  /// kRotorThrusts: the action is the command, lane by lane; a lane that does not run keeps
  /// its command. A record (lane record_lane's) shows it as a bare command (start_bare_output,
  /// as a whole run shows a controller without logged signals).
  struct ThrustActions {
    static constexpr const char* kNonFiniteCause = "the action holds a non-finite rotor thrust";
    const Group& g;
    std::span<const double> actions;  // of the group's first episode on
    const std::array<bool, kWidth>& running;
    std::size_t record_lane;
    const RotorMixer& mixer;  // record_lane's
    void adjust_references(ReferenceSignals<L>&) const {}
    [[gnu::always_inline]] void update(const L&, const SensedState<L>&,
                                       const ReferenceSignals<L>& r, double, L (&rotor)[4],
                                       ControllerOutput* record) {
      for (std::size_t lane = 0; lane < kWidth; ++lane) {
        for (std::size_t j = 0; j < 4; ++j) {
          set_lane(rotor[j], lane,
                   running[lane] ? actions[lane * 4 + j] : lane_value(g.state.command[j], lane));
        }
      }
      if (record == nullptr) [[likely]] return;
      start_bare_output(*record, lane_value(r.z_m, record_lane));
      for (int j = 0; j < 4; ++j) record->rotor_thrust_N[j] = lane_value(rotor[j], record_lane);
      bare_output_wrench(*record, mixer);
    }
  };

  /// kForceSetpoint: the law with the action's f_d in place of the schedule's; its signals go
  /// to the episodes that run.
  struct ForceSetpoints {
    static constexpr const char* kNonFiniteCause = "the controller produced a non-finite rotor command";
    LaneEngine& e;
    Group& g;
    std::size_t first;  // the group's first episode
    std::span<const double> actions;
    const std::array<bool, kWidth>& running;
    std::size_t record_lane;
    /// The action's f_d in place of the schedule's, in the lanes that run.
    void adjust_references(ReferenceSignals<L>& r) const {
      for (std::size_t lane = 0; lane < kWidth; ++lane) {
        if (running[lane]) set_lane(r.force_N, lane, actions[lane]);
      }
    }
    [[gnu::always_inline]] void update(const L& t_s, const SensedState<L>& m,
                                       ReferenceSignals<L>& r, double dt_s, L (&rotor)[4],
                                       ControllerOutput* record) {
      adjust_references(r);
      const LawOutput<L> o = Law::update(g.law, e.structure, g.memory, t_s, m, r, dt_s);
      for (int j = 0; j < 4; ++j) rotor[j] = o.rotor_N[j];
      if (record != nullptr) [[unlikely]] record_law_output(o, record_lane, *record);
      for (std::size_t lane = 0; lane < kWidth; ++lane) {
        if (!running[lane]) continue;
        EpisodeSignals& sig = e.batch.episodes_[first + lane].signals;
        sig.z_c_m = lane_value(o.z_c_m, lane);
        sig.z_cmd_m = lane_value(o.z_cmd_m, lane);
        sig.force_control_engaged = lane_value(o.engaged, lane) != 0;
      }
    }
  };

  explicit LaneEngine(EpisodeBatch& b)
      : batch(b),
        plan(SensorPlan::of(b.episodes_[0].simulator->scenario().sensors,
                            b.episodes_[0].simulator->scenario().time.physics_dt_s)),
        structure(Law::structure(b.episodes_[0].simulator->scenario())),
        groups((b.size() + kWidth - 1) / kWidth),
        references(groups.size() * kWidth),
        accumulators(groups.size() * kWidth),
        coefficients(b.size()) {
    for (std::size_t i = 0; i < b.size(); ++i) load(i, b.episodes_[i].simulator->scenario());
    for (std::size_t i = 0; i < groups.size() * kWidth; ++i) restart(i);
  }

  void load(std::size_t i, const Scenario& scenario) override {
    coefficients[i] = Law::coefficients(scenario);
  }
  void restart(std::size_t i) override { restart_slot(*this, i); }
  void step(std::span<const double> actions, std::span<const std::uint8_t> hold) override {
    step_groups(*this, actions, hold);
  }
  void write_signals(std::size_t i) override { write_signals(groups[i / kWidth], i % kWidth, i); }
  void observe(std::span<double> rows, std::span<double> rewards) override {
    observe_groups(*this, rows, rewards);
  }

  /// The episode of slot i: an idle lane of the last group repeats the group's first episode.
  std::size_t episode_of(std::size_t slot) const {
    return slot < batch.size() ? slot : slot - slot % kWidth;
  }

  /// Episode `i` (lane `lane` of g) at its current tick: its signals, from the measurement.
  [[gnu::always_inline]] void write_signals(Group& g, std::size_t lane, std::size_t i) {
    write_signals(g, lane, i, sensed(g));
  }

  /// Group g's truth and measurement at its lanes' current ticks: what their signals show
  /// (one copy for both with sensors that measure the truth itself).
  struct Sensed {
    struct None {};
    SensedState<L> truth;
    [[no_unique_address]] std::conditional_t<Sensors::kMeasuresTheTruth, None, SensedState<L>>
        apart;
    const SensedState<L>& measured() const {
      if constexpr (Sensors::kMeasuresTheTruth) {
        return truth;
      } else {
        return apart;
      }
    }
  };
  Sensed sensed(const Group& g) const {
    const typename C::State& st = g.state;
    Sensed now{true_state<L>(st.x, st.truth), {}};
    if constexpr (!Sensors::kMeasuresTheTruth) {
      now.apart = Sensors::measure(st.sensor, now.truth, st.tick, plan);
    }
    return now;
  }

  /// The same with `now`, sensed(g) (taken once for the lanes of a step).
  [[gnu::always_inline]] void write_signals(Group& g, std::size_t lane, std::size_t i,
                                            const Sensed& now) {
    const typename C::State& st = g.state;
    const SensedState<L>& m = now.measured();
    EpisodeBatch::Episode& e = batch.episodes_[i];
    EpisodeSignals& s = e.signals;
    s.tick = static_cast<long long>(lane_value(st.tick, lane));
    const double t = lane_value(st.t_s, lane);
    ControllerInput& in = s.measured;
    in.t_s = t;
    measured_input(m, lane, in);
    set_references(references[i]->at(t), in);
    s.truth_is_measured = Sensors::kMeasuresTheTruth;
    if constexpr (!Sensors::kMeasuresTheTruth) {
      s.truth_apart = in;  // the time and references; then the true state and contact
      measured_input(now.truth, lane, s.truth_apart);
    }
    for (std::size_t k = 0; k < 4; ++k) {
      s.command_N[k] = lane_value(st.command[k], lane);
      s.rotor_thrust_N[k] = rotor_thrust(st, k, lane);
    }
    s.penetration_m = lane_value(st.truth.contact.penetration_m, lane);
    s.saturated = lane_value(st.saturated, lane) != 0;
    if (batch.action_ == BatchAction::kRotorThrusts) s.z_cmd_m = in.z_ref_m;
    e.signals_current = true;
  }

  /// Lane `lane`'s rotor thrust k now (N): the lag's state, or the command.
  static double rotor_thrust(const typename C::State& st, std::size_t k, std::size_t lane) {
    if constexpr (kLag) {
      return lane_value(st.x[13 + k], lane);
    } else {
      return lane_value(st.command[k], lane);
    }
  }

  /// EpisodeBatch::observe, group by group: a lane whose signals are in the lanes straight
  /// from them (observation_row's layout), the others from their signals.
  static QUADFORCE_LANE_CLONES void observe_groups(LaneEngine& e, std::span<double> rows,
                                                   std::span<double> rewards) {
    const std::size_t n = e.batch.size();
    for (std::size_t gi = 0; gi < e.groups.size(); ++gi) {
      Group& g = e.groups[gi];
      const typename C::State& st = g.state;
      const std::size_t first = gi * kWidth;
      const Sensed now = e.sensed(g);  // (an optional of it, taken when needed, cost 55 per row)
      for (std::size_t lane = 0; lane < kWidth && first + lane < n; ++lane) {
        const std::size_t i = first + lane;
        const EpisodeBatch::Episode& episode = e.batch.episodes_[i];
        double* o = rows.data() + i * kObservationSize;
        if (episode.signals_current) {
          observation_row(episode.signals, o);
          if (!rewards.empty()) rewards[i] = force_tracking_reward(episode.signals);
          continue;
        }
        const SensedState<L>& m = now.measured();
        const double t = lane_value(st.t_s, lane);
        const ReferencesAt& r = e.references[i]->at(t);
        o[0] = t;
        for (std::size_t k = 0; k < 3; ++k) {
          o[1 + k] = lane_value(m.state[k], lane);
          o[4 + k] = lane_value(m.state[3 + k], lane);
          o[10 + k] = lane_value(m.state[10 + k], lane);
        }
        o[7] = lane_value(m.roll_rad, lane);
        o[8] = lane_value(m.pitch_rad, lane);
        o[9] = lane_value(m.yaw_rad, lane);
        for (std::size_t k = 0; k < 4; ++k) o[13 + k] = rotor_thrust(st, k, lane);
        o[17] = lane_value(m.f_contact_N, lane);
        o[18] = r.force_N;
        o[19] = r.z_m;
        o[20] = r.yaw_rad;
        if (rewards.empty()) continue;
        rewards[i] = force_tracking_reward(lane_value(now.truth.f_contact_N, lane), r.force_N,
                                           lane_value(now.truth.cos_roll_cos_pitch, lane),
                                           lane_value(st.saturated, lane) != 0);
      }
    }
  }

  static QUADFORCE_LANE_CLONES void restart_slot(LaneEngine& e, std::size_t slot) {
    Group& g = e.groups[slot / kWidth];
    typename C::State& st = g.state;
    const std::size_t lane = slot % kWidth;
    const std::size_t i = e.episode_of(slot);
    EpisodeBatch::Episode& episode = e.batch.episodes_[i];
    const Simulator& sim = *episode.simulator;
    scatter_to_lane<PlantCoefficients>(g.model.plant, lane, sim.plant().coefficients());
    scatter_to_lane<EnvelopeLimits>(g.model.envelope, lane, sim.envelope());
    set_lane(g.model.last_tick, lane, double(sim.ticks().physics_steps));
    if constexpr (!kNoLaw) {
      scatter_to_lane<Law::template Coefficients>(g.law, lane, e.coefficients[i]);
      zero_the_lane<kIsLanes<L>>(g.memory, lane);  // a law's memory starts at zero
    }
    zero_the_lane<kIsLanes<L>>(st, lane);
    start_lane_metrics(g.metrics, lane, sim.scenario(), e.accumulators[slot]);
    const VehicleState x0 = sim.initial_state();
    const FlatState<double, kLag> flat = Plant::flatten<kLag>(x0);
    for (std::size_t k = 0; k < flat.size(); ++k) set_lane(st.x[k], lane, flat[k]);
    set_lane(st.t_s, lane, sim.time_of(0));
    st.yaw.restart_lane(lane, sim.scenario().initial.attitude.yaw_rad);
    e.references[slot].emplace(sim.scenario().references);
    // The sense stage of tick 0 for this lane alone: the other lanes keep their tick's.
    YawUnwrapper<L> yaw = st.yaw;
    FrictionAnchors<L> friction = st.friction;
    const TickTruth<L> truth = sense<C>(g.model, st.x, yaw, friction, sim.plant());
    copy_the_lane<kIsLanes<L>>(st.truth, truth, lane);
    copy_the_lane<kIsLanes<L>>(st.friction, friction, lane);
    st.yaw.restart_lane(lane, lane_value(yaw.unwrapped(), lane));
    // The sensors' first sample (the other lanes' at their tick, if due, are taken again: the
    // same truth, the same numbers).
    sample_sensors<C>(st, e.plan);
    if (slot != i) return;
    // Its trajectory from this start on, if the batch records it.
    if (e.batch.recorded_ == i) {
      e.recording = Samples(e.batch.recording_sink_, sim.ticks().output_every, e.plan, lane);
      e.recording_group = gi_of(slot);
    } else if (e.recording_group == gi_of(slot) && e.recording.lane() == lane) {
      e.recording = Samples(nullptr, 1, e.plan);
      e.recording_group = kNoGroup;
    }
    EpisodeSignals& s = episode.signals;
    s = EpisodeSignals{};
    episode.cause.clear();
    e.write_signals(g, lane, i);
    try {
      sim.check_envelope(x0, s.measured.t_s);
    } catch (const SimulationDiverged& d) {
      s.end = EpisodeEnd::kDiverged;
      episode.cause = d.cause();
      episode.summary = e.metrics_of(gi_of(slot)).finish(lane, 0, false);
      mark_diverged(episode.summary, d);
    }
  }

  static std::size_t gi_of(std::size_t slot) { return slot / kWidth; }

  /// The metrics of group gi's lanes, over the group's every-tick part (in place) and its
  /// slots' accumulators.
  using Metrics = RunMetrics<L, std::array<episode::MetricsAccumulator*, kWidth>,
                             episode::LaneMetrics<L>&>;
  Metrics metrics_of(std::size_t gi) {
    std::array<episode::MetricsAccumulator*, kWidth> of;
    for (std::size_t lane = 0; lane < kWidth; ++lane) of[lane] = &*accumulators[gi * kWidth + lane];
    return Metrics(groups[gi].metrics, of);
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
      // Paused (the caller's hold flags): running, but kept where they are this step.
      std::array<bool, kWidth> paused{};
      bool any_running = false, any_paused = false;
      for (std::size_t lane = 0; lane < kWidth; ++lane) {
        const std::size_t i = first + lane;
        const bool runs = i < n && b.episodes_[i].signals.end == EpisodeEnd::kRunning;
        paused[lane] = runs && !hold.empty() && hold[i] != 0;
        lanes.running[lane] = runs && !paused[lane];
        lanes.simulator[lane] = b.episodes_[e.episode_of(i)].simulator.get();
        lanes.references[lane] = &*e.references[i];
        any_running = any_running || lanes.running[lane];
        any_paused = any_paused || paused[lane];
      }
      if (!any_running) continue;
      // The group advances as a whole: paused lanes get their numbers back afterwards.
      // (Into a member: a std::optional<Group> on the stack cost some 800 instructions per
      // group and step even when empty, 40 % of a 1024-env step's engine, callgrind.)
      if (any_paused) e.before_step = g;
      const std::array<bool, kWidth> running = lanes.running;  // this step's, for the actions
      Metrics metrics = e.metrics_of(gi);
      // Lane `lane` ends: its signals stay as they are at this tick, its summary is taken.
      const auto on_end = [&](std::size_t lane, LaneEnd how, const SimulationDiverged* d,
                              long long steps) {
        EpisodeBatch::Episode& episode = b.episodes_[first + lane];
        e.write_signals(g, lane, first + lane);
        episode.signals.end = how == LaneEnd::kDuration ? EpisodeEnd::kDuration
                                                        : EpisodeEnd::kDiverged;
        episode.cause = d != nullptr ? d->cause() : std::string();
        episode.summary = metrics.finish(lane, steps, how == LaneEnd::kDuration);
        if (d != nullptr) mark_diverged(episode.summary, *d);
      };
      const std::span<const double> group_actions =
          actions.subspan(first * width, std::min(kWidth, n - first) * width);
      Samples& samples = gi == e.recording_group ? e.recording : e.no_recording;
      BothObservers<Metrics, Samples> observers{metrics, samples};
      if constexpr (kNoLaw) {
        ThrustActions control{g, group_actions, running, samples.lane(),
                              lanes.simulator[samples.lane()]->plant().mixer()};
        advance<C, true>(g.model, g.state, lanes, control, observers, on_end);
      } else {
        ForceSetpoints control{e, g, first, group_actions, running, samples.lane()};
        advance<C, true>(g.model, g.state, lanes, control, observers, on_end);
      }
      // The lanes that ran hold their signals until asked for (EpisodeBatch::signals, observe).
      for (std::size_t lane = 0; lane < kWidth; ++lane) {
        if (lanes.running[lane]) b.episodes_[first + lane].signals_current = false;
        if (paused[lane]) {
          copy_the_lane<kIsLanes<L>>(g, e.before_step, lane);
          lanes.references[lane]->mark_moved();  // its references' copy came back with it
        }
      }
    }
  }

  EpisodeBatch& batch;
  SensorPlan plan;  ///< the batch's sensors (the same in every episode)
  typename Law::Structure structure;
  std::vector<Group> groups;
  std::vector<std::optional<ReferenceTracker>> references;  // per slot, into its scenario
  std::vector<std::optional<episode::MetricsAccumulator>> accumulators;  // per slot
  /// The trajectory of the episode the batch records (EpisodeBatch::record), in group
  /// recording_group; the other groups observe no_recording, which has no sink.
  static constexpr std::size_t kNoGroup = static_cast<std::size_t>(-1);
  Group before_step;  ///< a group with paused lanes as the step found it
  Samples recording{nullptr, 1, SensorPlan{}};
  Samples no_recording{nullptr, 1, SensorPlan{}};
  std::size_t recording_group = kNoGroup;
  std::vector<typename Law::template Coefficients<double>> coefficients;  // per episode
};


/// The batch engine of `batch`'s episodes (they fit one another: EpisodeBatch checks) with Law:
/// its sensor model, lag, kind of surface, and lanes or (a tool away from the centre of
/// gravity, one episode) not.
template <class Law>
std::unique_ptr<BatchEngine> make_batch_engine(EpisodeBatch& batch) {
  const Simulator& first = *batch.episodes_[0].simulator;
  return with_sensor_model(first.scenario().sensors.model, [&]<class Sensors>() {
    const auto make = [&]<bool kLag>() -> std::unique_ptr<BatchEngine> {
      if (batch.tool_engine_) {
        return std::make_unique<LaneEngine<Sensors, double, kLag, false, true, Law>>(batch);
      }
      if (first.plant().ceiling()) {
        return std::make_unique<LaneEngine<Sensors, Lanes4, kLag, true, false, Law>>(batch);
      }
      return std::make_unique<LaneEngine<Sensors, Lanes4, kLag, false, false, Law>>(batch);
    };
    return first.plant().has_lag() ? make.template operator()<true>()
                                   : make.template operator()<false>();
  });
}

}  // namespace quadforce::engine
