// EpisodeBatch (sim/episode_batch.hpp): the batch's bookkeeping, and its engine, the tick
// pipeline's stages (sim/tick_pipeline.hpp) on groups of four episodes in SIMD lanes, driven
// one control period per step. The stages are the pipeline's own templates called in the
// pipeline's order, so that each lane gives the bits of its episode run alone; what differs
// is who holds the loop: the caller, between steps. The engine's functions are compiled once
// per instruction set (QUADFORCE_LANE_CLONES) and hand Lanes4 values to each other through
// memory only.
#include "quadforce/sim/episode_batch.hpp"

#include <array>
#include <optional>
#include <type_traits>
#include <sstream>
#include <stdexcept>

#include "quadforce/lanes/lanes4.hpp"
#include "quadforce/sim/controller_registry.hpp"
#include "quadforce/sim/paper_controller_params.hpp"
#include "quadforce/sim/references.hpp"
#include "quadforce/sim/tick_pipeline.hpp"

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
  static constexpr batch_detail::ContactBranch kBranch =
      kCeiling ? batch_detail::ContactBranch::kCeiling : batch_detail::ContactBranch::kGeneral;

  /// Four episodes' numbers, lane i of each the episode of slot 4 g + i. Aligned for AVX:
  /// code compiled for the baseline gives Lanes4 16-byte alignment, and the AVX2 copy of the
  /// engine's functions, which assumes 32, would otherwise fault on half of the heap's groups.
  struct alignas(32) Group {
    PlantCoefficients<L> plant;
    EnvelopeLimits<L> envelope;
    ClosedLoopCoefficients<L> law;  // kForceSetpoint
    ClosedLoopMemory<L> memory{};
    FlatState<L, kLag> x{};
    L command[4] = {};  ///< saturated rotor command (N), held for the control period
    L held_U[4] = {};   ///< its rotor wrench (without lag)
    Mask<L> saturated{};
    YawUnwrapper<L> yaw{L{}};
    pipeline::TickTruth<L> truth{};  ///< the sense stage's at the current tick
    L t_s{};                         ///< each lane's time (s)
  };

  explicit LaneEngine(EpisodeBatch& b)
      : batch(b), groups((b.size() + kWidth - 1) / kWidth), references(b.size()) {
    if (const PaperController* c = b.episodes_[0].controller.get()) structure = c->structure();
    for (std::size_t i = 0; i < groups.size() * kWidth; ++i) restart(i);
  }

  void restart(std::size_t i) override { restart_slot(*this, i); }
  void step(std::span<const double> actions, std::span<const std::uint8_t> hold) override {
    step_groups(*this, actions, hold);
  }

  /// The one episode's plant (kTool: the tool away from the centre of gravity).
  const Plant& lone_plant() const { return batch.episodes_[0].simulator->plant_; }

  /// The sense stage at the group's state; `yaw` unwraps (a copy when only some lanes take it).
  [[gnu::always_inline]] pipeline::TickTruth<L> sense(const Group& g, YawUnwrapper<L>& yaw) const {
    pipeline::TickTruth<L> truth;
    truth.R = rotation_entries(g.x[6], g.x[7], g.x[8], g.x[9]);
    truth.euler = euler_from_entries(truth.R);
    truth.euler.yaw_rad = yaw.update(truth.euler.yaw_rad);
    const L z_W_in_B[3] = {truth.R.r20, truth.R.r21, truth.R.r22};
    if constexpr (kTool) {  // the Simulator's loop with a tool: its branch chosen per call
      const ToolOffset& tool = lone_plant().tool();
      truth.contact = is_ceiling(g.plant.surface)
                          ? contact_wrench_at<true>(g.plant.surface, tool, g.x, z_W_in_B)
                          : contact_wrench_at<false>(g.plant.surface, tool, g.x, z_W_in_B);
    } else {
      truth.contact = contact_wrench_at<kCeiling>(g.plant.surface, ToolOffset{}, g.x, z_W_in_B);
    }
    return truth;
  }

  /// Lane `lane`'s held command (N).
  static Vec4 held_command(const Group& g, std::size_t lane) {
    return Vec4(lane_value(g.command[0], lane), lane_value(g.command[1], lane),
                lane_value(g.command[2], lane), lane_value(g.command[3], lane));
  }

  /// Episode `i` (lane `lane` of g) at its current tick: its signals, from the measurement m.
  [[gnu::always_inline]] void write_signals(Group& g, std::size_t lane, std::size_t i,
                                            const SensedState<L>& m) {
    Episode& e = batch.episodes_[i];
    EpisodeSignals& s = e.signals;
    const double t = e.simulator->time_of(s.tick);
    set_lane(g.t_s, lane, t);
    ControllerInput& in = s.measured;
    in.t_s = t;
    pipeline::measured_input(m, lane, in);
    const ReferencesAt& r = references[i]->at(t);
    in.z_ref_m = r.flight.z_m;
    in.roll_ref_rad = r.flight.roll_rad;
    in.pitch_ref_rad = r.flight.pitch_rad;
    in.yaw_ref_rad = r.flight.yaw_rad;
    in.f_desired_N = r.force_N;
    for (std::size_t k = 0; k < 4; ++k) {
      s.command_N[k] = lane_value(g.command[k], lane);
      if constexpr (kLag) {
        s.rotor_thrust_N[k] = lane_value(g.x[13 + k], lane);
      } else {
        s.rotor_thrust_N[k] = lane_value(g.command[k], lane);
      }
    }
    s.penetration_m = lane_value(g.truth.contact.penetration_m, lane);
    s.saturated = lane_value(g.saturated, lane) != 0;
    if (batch.action_ == BatchAction::kRotorThrusts) s.z_cmd_m = in.z_ref_m;
  }

  static QUADFORCE_LANE_CLONES void restart_slot(LaneEngine& e, std::size_t slot) {
    Group& g = e.groups[slot / kWidth];
    const std::size_t lane = slot % kWidth;
    // An idle lane of the last group repeats the group's first episode; nothing reads it.
    const std::size_t i = slot < e.batch.size() ? slot : slot - lane;
    Episode& episode = e.batch.episodes_[i];
    const Simulator& sim = *episode.simulator;
    scatter_to_lane<PlantCoefficients>(g.plant, lane, sim.plant_.coefficients());
    scatter_to_lane<EnvelopeLimits>(g.envelope, lane, sim.envelope_);
    if (episode.controller) {
      scatter_to_lane<ClosedLoopCoefficients>(g.law, lane, episode.controller->coefficients());
    }
    zero_the_lane<kIsLanes<L>>(g.memory, lane);  // ClosedLoopMemory<double>{} is all zeros
    const VehicleState x0 = sim.initial_state();
    const FlatState<double, kLag> flat = Plant::flatten<kLag>(x0);
    for (std::size_t k = 0; k < flat.size(); ++k) set_lane(g.x[k], lane, flat[k]);
    for (int k = 0; k < 4; ++k) {
      set_lane(g.command[k], lane, 0.0);
      set_lane(g.held_U[k], lane, 0.0);
    }
    set_mask_lane(g.saturated, lane, false);
    g.yaw.restart_lane(lane, sim.scenario_.initial.attitude.yaw_rad);
    // The sense stage of tick 0 for this lane alone: the other lanes keep their tick's.
    YawUnwrapper<L> yaw = g.yaw;
    const pipeline::TickTruth<L> truth = e.sense(g, yaw);
    copy_the_lane<kIsLanes<L>>(g.truth, truth, lane);
    g.yaw.restart_lane(lane, lane_value(yaw.unwrapped(), lane));
    if (slot != i) return;
    e.references[i].emplace(sim.scenario_.references);
    EpisodeSignals& s = episode.signals;
    s = EpisodeSignals{};
    episode.cause.clear();
    const SensedState<L> m = Sensors::measure(pipeline::true_state<L>(g.x, g.truth));
    e.write_signals(g, lane, i, m);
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
    const Scenario& first = b.episodes_[0].simulator->scenario_;
    const double dt = first.time.physics_dt_s;
    const double control_dt = first.time.control_dt_s;
    for (std::size_t gi = 0; gi < e.groups.size(); ++gi) {
      Group& g = e.groups[gi];
      std::array<bool, kWidth> running{};
      std::array<bool, kWidth> held{};  // running, but held where they are this step
      bool any_running = false, any_held = false;
      for (std::size_t lane = 0; lane < kWidth; ++lane) {
        const std::size_t i = gi * kWidth + lane;
        const bool runs = i < n && b.episodes_[i].signals.end == EpisodeEnd::kRunning;
        held[lane] = runs && !hold.empty() && hold[i] != 0;
        running[lane] = runs && !held[lane];
        any_running = any_running || running[lane];
        any_held = any_held || held[lane];
      }
      if (!any_running) continue;
      // The group advances as a whole: held lanes get their numbers back afterwards.
      std::optional<Group> before;
      if (any_held) before.emplace(g);
      // Lane `lane` ends now: its signals stay as they are at this tick.
      const auto end = [&](std::size_t lane, EpisodeEnd how, const std::string& cause) {
        Episode& episode = b.episodes_[gi * kWidth + lane];
        episode.signals.end = how;
        episode.cause = cause;
        running[lane] = false;
      };

      // control: the action, or the paper's law with the action's f_d, at each lane's tick.
      L rotor[4] = {};
      const SensedState<L> m = Sensors::measure(pipeline::true_state<L>(g.x, g.truth));
      if (b.action_ == BatchAction::kRotorThrusts) {
        for (std::size_t lane = 0; lane < kWidth; ++lane) {
          const std::size_t i = gi * kWidth + lane;
          for (std::size_t j = 0; j < 4; ++j) {
            set_lane(rotor[j], lane,
                     running[lane] ? actions[i * width + j] : lane_value(g.command[j], lane));
          }
        }
      } else {
        pipeline::ReferenceSignals<L> r{};
        for (std::size_t lane = 0; lane < kWidth; ++lane) {
          const std::size_t i = gi * kWidth + lane;
          if (!running[lane]) continue;
          const ControllerInput& in = b.episodes_[i].signals.measured;
          set_lane(r.z_m, lane, in.z_ref_m);
          set_lane(r.roll_rad, lane, in.roll_ref_rad);
          set_lane(r.pitch_rad, lane, in.pitch_ref_rad);
          set_lane(r.yaw_rad, lane, in.yaw_ref_rad);
          set_lane(r.force_N, lane, actions[i * width]);
        }
        const FlightSignals<L> s{r.z_m,       r.roll_rad,          r.pitch_rad,
                                 r.yaw_rad,   m.state[2],          m.state[5],
                                 m.roll_rad,  m.pitch_rad,         m.yaw_rad,
                                 m.roll_rate_rad_s, m.pitch_rate_rad_s, m.yaw_rate_rad_s,
                                 m.cos_roll_cos_pitch};
        const ClosedLoopOutput<L> o = closed_loop_law(g.law, e.structure, g.memory, g.t_s, s,
                                                      m.f_contact_N, r.force_N, control_dt);
        for (int j = 0; j < 4; ++j) rotor[j] = o.flight.rotor_forces_N[j];
        for (std::size_t lane = 0; lane < kWidth; ++lane) {
          if (!running[lane]) continue;
          EpisodeSignals& sig = b.episodes_[gi * kWidth + lane].signals;
          sig.z_c_m = lane_value(o.force.z_c_m, lane);
          sig.z_cmd_m = lane_value(o.force.z_cmd_m, lane);
          sig.force_control_engaged = lane_value(o.force.engaged, lane) != 0;
        }
      }
      // actuate
      const Mask<L> finite = ((rotor[0] - rotor[0]) + (rotor[1] - rotor[1]) +
                              (rotor[2] - rotor[2]) + (rotor[3] - rotor[3])) == broadcast<L>(0.0);
      for (std::size_t lane = 0; lane < kWidth; ++lane) {
        if (running[lane] && lane_value(finite, lane) == 0) {
          end(lane, EpisodeEnd::kDiverged,
              b.action_ == BatchAction::kRotorThrusts
                  ? "the action holds a non-finite rotor thrust"
                  : "the controller produced a non-finite rotor command");
        }
      }
      for (int j = 0; j < 4; ++j) g.command[j] = saturated_thrust(g.plant, rotor[j]);
      if constexpr (kIsLanes<L>) {
        g.saturated = (rotor[0] != g.command[0]) | (rotor[1] != g.command[1]) |
                      (rotor[2] != g.command[2]) | (rotor[3] != g.command[3]);
      } else {
        g.saturated = rotor[0] != g.command[0] || rotor[1] != g.command[1] ||
                      rotor[2] != g.command[2] || rotor[3] != g.command[3];
      }
      if constexpr (kLag) {
        // The motors start at the first command.
        for (std::size_t lane = 0; lane < kWidth; ++lane) {
          if (!running[lane] || b.episodes_[gi * kWidth + lane].signals.tick != 0) continue;
          for (std::size_t j = 0; j < 4; ++j) set_lane(g.x[13 + j], lane, lane_value(g.command[j], lane));
        }
      } else {
        rotor_wrench(g.plant, g.command, g.held_U);
      }

      // integrate and sense, tick by tick, to the end of the control period
      for (long long k = 0; k < b.control_every_; ++k) {
        if constexpr (kTool) {  // as the Simulator's loop integrates one episode with a tool
          if (e.lone_plant().tool_at_cg()) {
            g.x = batch_detail::rk4_lane_step<L, kLag>(g.plant, g.x, g.command, g.held_U, dt);
          } else {
            const Vec4 F = held_command(g, 0);
            g.x = Plant::flatten<kLag>(
                e.lone_plant().rk4_step(batch_detail::lane_of<L, kLag>(g.x, 0, F), F, dt));
          }
        } else {
          g.x = batch_detail::rk4_lane_step<L, kLag, kBranch>(g.plant, g.x, g.command, g.held_U, dt);
        }
        const L* thrust = g.command;
        if constexpr (kLag) thrust = &g.x[13];
        const Mask<L> inside = episode::inside_envelope(
            g.envelope, episode::StateView<L>{&g.x[0], &g.x[3], &g.x[6], &g.x[10], thrust});
        g.truth = e.sense(g, g.yaw);
        bool still = false;
        for (std::size_t lane = 0; lane < kWidth; ++lane) {
          if (!running[lane]) continue;
          const std::size_t i = gi * kWidth + lane;
          Episode& episode = b.episodes_[i];
          const long long tick = ++episode.signals.tick;
          if (lane_value(inside, lane) == 0) {
            const Vec4 command = held_command(g, lane);
            try {
              episode.simulator->throw_diverged(batch_detail::lane_of<L, kLag>(g.x, lane, command),
                                                episode.simulator->time_of(tick));
            } catch (const SimulationDiverged& d) {
              e.write_signals(g, lane, i, Sensors::measure(pipeline::true_state<L>(g.x, g.truth)));
              end(lane, EpisodeEnd::kDiverged, d.cause());
            }
          } else if (tick == episode.simulator->ticks_.physics_steps) {
            e.write_signals(g, lane, i, Sensors::measure(pipeline::true_state<L>(g.x, g.truth)));
            end(lane, EpisodeEnd::kDuration, std::string());
          }
          still = still || running[lane];
        }
        if (!still) break;
      }
      const SensedState<L> now = Sensors::measure(pipeline::true_state<L>(g.x, g.truth));
      for (std::size_t lane = 0; lane < kWidth; ++lane) {
        if (running[lane]) e.write_signals(g, lane, gi * kWidth + lane, now);
        if (held[lane]) copy_the_lane<kIsLanes<L>>(g, *before, lane);
      }
    }
  }

  EpisodeBatch& batch;
  ClosedLoopStructure structure;
  std::vector<Group> groups;
  std::vector<std::optional<ReferenceTracker>> references;  // per episode, into its scenario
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
