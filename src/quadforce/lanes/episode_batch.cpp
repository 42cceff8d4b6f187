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
#include <sstream>
#include <stdexcept>

#include "quadforce/lanes/lanes4.hpp"
#include "quadforce/sim/controller_registry.hpp"
#include "quadforce/sim/paper_controller_params.hpp"
#include "quadforce/sim/references.hpp"
#include "quadforce/sim/tick_pipeline.hpp"

namespace quadforce {
namespace {

constexpr std::size_t kLanes = batch_detail::kLanes;

/// The text of its arguments, numbers in full precision (messages: the core has no fmt).
template <class... A>
std::string text(const A&... parts) {
  std::ostringstream s;
  s.precision(17);
  (s << ... << parts);
  return s.str();
}

}  // namespace

struct EpisodeBatch::Engine {
  virtual ~Engine() = default;
  /// Slot i (an episode, or an idle lane of the last group) takes its episode's data anew.
  virtual void restart(std::size_t i) = 0;
  virtual void step(std::span<const double> actions, std::span<const std::uint8_t> hold) = 0;
};

template <class Sensors, bool kLag, bool kCeiling>
struct EpisodeBatch::LaneEngine final : EpisodeBatch::Engine {
  using L = Lanes4;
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
      : batch(b), groups((b.size() + kLanes - 1) / kLanes), references(b.size()) {
    if (const PaperController* c = b.episodes_[0].controller.get()) structure = c->structure();
    for (std::size_t i = 0; i < groups.size() * kLanes; ++i) restart(i);
  }

  void restart(std::size_t i) override { restart_slot(*this, i); }
  void step(std::span<const double> actions, std::span<const std::uint8_t> hold) override {
    step_groups(*this, actions, hold);
  }

  /// The sense stage at the group's state; `yaw` unwraps (a copy when only some lanes take it).
  [[gnu::always_inline]] static pipeline::TickTruth<L> sense(const Group& g, YawUnwrapper<L>& yaw) {
    pipeline::TickTruth<L> truth;
    truth.R = rotation_entries(g.x[6], g.x[7], g.x[8], g.x[9]);
    truth.euler = euler_from_entries(truth.R);
    truth.euler.yaw_rad = yaw.update(truth.euler.yaw_rad);
    const L z_W_in_B[3] = {truth.R.r20, truth.R.r21, truth.R.r22};
    truth.contact = contact_wrench_at<kCeiling>(g.plant.surface, ToolOffset{}, g.x, z_W_in_B);
    return truth;
  }

  /// Episode `i` (lane `lane` of g) at its current tick: its signals, from the measurement m.
  [[gnu::always_inline]] void write_signals(Group& g, std::size_t lane, std::size_t i,
                                            const SensedState<L>& m) {
    Episode& e = batch.episodes_[i];
    EpisodeSignals& s = e.signals;
    const double t = e.simulator->time_of(s.tick);
    g.t_s[lane] = t;
    ControllerInput& in = s.measured;
    in.t_s = t;
    for (int k = 0; k < 3; ++k) {
      in.p_W_m[k] = m.state[k][lane];
      in.v_W_m_s[k] = m.state[3 + k][lane];
      in.w_B_rad_s[k] = m.state[10 + k][lane];
      in.force_W_N[k] = m.force_W_N[k][lane];
      in.torque_B_Nm[k] = m.torque_B_Nm[k][lane];
    }
    for (int k = 0; k < 4; ++k) in.q_WB[k] = m.state[6 + k][lane];
    in.roll_rad = m.roll_rad[lane];
    in.pitch_rad = m.pitch_rad[lane];
    in.yaw_rad = m.yaw_rad[lane];
    in.roll_rate_rad_s = m.roll_rate_rad_s[lane];
    in.pitch_rate_rad_s = m.pitch_rate_rad_s[lane];
    in.yaw_rate_rad_s = m.yaw_rate_rad_s[lane];
    in.cos_roll_cos_pitch = m.cos_roll_cos_pitch[lane];
    in.f_contact_N = m.f_contact_N[lane];
    const ReferencesAt& r = references[i]->at(t);
    in.z_ref_m = r.flight.z_m;
    in.roll_ref_rad = r.flight.roll_rad;
    in.pitch_ref_rad = r.flight.pitch_rad;
    in.yaw_ref_rad = r.flight.yaw_rad;
    in.f_desired_N = r.force_N;
    for (std::size_t k = 0; k < 4; ++k) {
      s.command_N[k] = g.command[k][lane];
      if constexpr (kLag) {
        s.rotor_thrust_N[k] = g.x[13 + k][lane];
      } else {
        s.rotor_thrust_N[k] = g.command[k][lane];
      }
    }
    s.penetration_m = g.truth.contact.penetration_m[lane];
    s.saturated = g.saturated[lane] != 0;
    if (batch.action_ == BatchAction::kRotorThrusts) s.z_cmd_m = in.z_ref_m;
  }

  static QUADFORCE_LANE_CLONES void restart_slot(LaneEngine& e, std::size_t slot) {
    Group& g = e.groups[slot / kLanes];
    const std::size_t lane = slot % kLanes;
    // An idle lane of the last group repeats the group's first episode; nothing reads it.
    const std::size_t i = slot < e.batch.size() ? slot : slot - lane;
    Episode& episode = e.batch.episodes_[i];
    const Simulator& sim = *episode.simulator;
    scatter_lane<PlantCoefficients>(g.plant, lane, sim.plant_.coefficients());
    scatter_lane<EnvelopeLimits>(g.envelope, lane, sim.envelope_);
    if (episode.controller) {
      scatter_lane<ClosedLoopCoefficients>(g.law, lane, episode.controller->coefficients());
    }
    zero_lane(g.memory, lane);  // ClosedLoopMemory<double>{} is all zeros
    const VehicleState x0 = sim.initial_state();
    const FlatState<double, kLag> flat = Plant::flatten<kLag>(x0);
    for (std::size_t k = 0; k < flat.size(); ++k) g.x[k][lane] = flat[k];
    for (int k = 0; k < 4; ++k) g.command[k][lane] = g.held_U[k][lane] = 0.0;
    g.saturated[lane] = 0;
    g.yaw.restart_lane(lane, sim.scenario_.initial.attitude.yaw_rad);
    // The sense stage of tick 0 for this lane alone: the other lanes keep their tick's.
    YawUnwrapper<L> yaw = g.yaw;
    const pipeline::TickTruth<L> truth = sense(g, yaw);
    copy_lane(g.truth, truth, lane);
    g.yaw.restart_lane(lane, yaw.unwrapped()[lane]);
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
      std::array<bool, kLanes> running{};
      std::array<bool, kLanes> held{};  // running, but held where they are this step
      bool any_running = false, any_held = false;
      for (std::size_t lane = 0; lane < kLanes; ++lane) {
        const std::size_t i = gi * kLanes + lane;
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
        Episode& episode = b.episodes_[gi * kLanes + lane];
        episode.signals.end = how;
        episode.cause = cause;
        running[lane] = false;
      };

      // control: the action, or the paper's law with the action's f_d, at each lane's tick.
      L rotor[4] = {};
      const SensedState<L> m = Sensors::measure(pipeline::true_state<L>(g.x, g.truth));
      if (b.action_ == BatchAction::kRotorThrusts) {
        for (std::size_t lane = 0; lane < kLanes; ++lane) {
          const std::size_t i = gi * kLanes + lane;
          for (std::size_t j = 0; j < 4; ++j) {
            rotor[j][lane] = running[lane] ? actions[i * width + j] : g.command[j][lane];
          }
        }
      } else {
        pipeline::ReferenceSignals<L> r{};
        for (std::size_t lane = 0; lane < kLanes; ++lane) {
          const std::size_t i = gi * kLanes + lane;
          if (!running[lane]) continue;
          const ControllerInput& in = b.episodes_[i].signals.measured;
          r.z_m[lane] = in.z_ref_m;
          r.roll_rad[lane] = in.roll_ref_rad;
          r.pitch_rad[lane] = in.pitch_ref_rad;
          r.yaw_rad[lane] = in.yaw_ref_rad;
          r.force_N[lane] = actions[i * width];
        }
        const FlightSignals<L> s{r.z_m,       r.roll_rad,          r.pitch_rad,
                                 r.yaw_rad,   m.state[2],          m.state[5],
                                 m.roll_rad,  m.pitch_rad,         m.yaw_rad,
                                 m.roll_rate_rad_s, m.pitch_rate_rad_s, m.yaw_rate_rad_s,
                                 m.cos_roll_cos_pitch};
        const ClosedLoopOutput<L> o = closed_loop_law(g.law, e.structure, g.memory, g.t_s, s,
                                                      m.f_contact_N, r.force_N, control_dt);
        for (int j = 0; j < 4; ++j) rotor[j] = o.flight.rotor_forces_N[j];
        for (std::size_t lane = 0; lane < kLanes; ++lane) {
          if (!running[lane]) continue;
          EpisodeSignals& sig = b.episodes_[gi * kLanes + lane].signals;
          sig.z_c_m = o.force.z_c_m[lane];
          sig.z_cmd_m = o.force.z_cmd_m[lane];
          sig.force_control_engaged = o.force.engaged[lane] != 0;
        }
      }
      // actuate
      const Mask<L> finite = ((rotor[0] - rotor[0]) + (rotor[1] - rotor[1]) +
                              (rotor[2] - rotor[2]) + (rotor[3] - rotor[3])) == broadcast<L>(0.0);
      for (std::size_t lane = 0; lane < kLanes; ++lane) {
        if (running[lane] && finite[lane] == 0) {
          end(lane, EpisodeEnd::kDiverged,
              b.action_ == BatchAction::kRotorThrusts
                  ? "the action holds a non-finite rotor thrust"
                  : "the controller produced a non-finite rotor command");
        }
      }
      for (int j = 0; j < 4; ++j) g.command[j] = saturated_thrust(g.plant, rotor[j]);
      g.saturated = (rotor[0] != g.command[0]) | (rotor[1] != g.command[1]) |
                    (rotor[2] != g.command[2]) | (rotor[3] != g.command[3]);
      if constexpr (kLag) {
        // The motors start at the first command.
        for (std::size_t lane = 0; lane < kLanes; ++lane) {
          if (!running[lane] || b.episodes_[gi * kLanes + lane].signals.tick != 0) continue;
          for (std::size_t j = 0; j < 4; ++j) g.x[13 + j][lane] = g.command[j][lane];
        }
      } else {
        rotor_wrench(g.plant, g.command, g.held_U);
      }

      // integrate and sense, tick by tick, to the end of the control period
      for (long long k = 0; k < b.control_every_; ++k) {
        g.x = batch_detail::rk4_lane_step<L, kLag, kBranch>(g.plant, g.x, g.command, g.held_U, dt);
        const L* thrust = g.command;
        if constexpr (kLag) thrust = &g.x[13];
        const Mask<L> inside = episode::inside_envelope(
            g.envelope, episode::StateView<L>{&g.x[0], &g.x[3], &g.x[6], &g.x[10], thrust});
        g.truth = sense(g, g.yaw);
        bool still = false;
        for (std::size_t lane = 0; lane < kLanes; ++lane) {
          if (!running[lane]) continue;
          const std::size_t i = gi * kLanes + lane;
          Episode& episode = b.episodes_[i];
          const long long tick = ++episode.signals.tick;
          if (inside[lane] == 0) {
            const Vec4 command(g.command[0][lane], g.command[1][lane], g.command[2][lane],
                            g.command[3][lane]);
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
      for (std::size_t lane = 0; lane < kLanes; ++lane) {
        if (running[lane]) e.write_signals(g, lane, gi * kLanes + lane, now);
        if (held[lane]) copy_lane(g, *before, lane);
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
  episodes_.reserve(scenarios.size());
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    auto sim = std::make_unique<const Simulator>(scenarios[i]);
    if (const std::string why = misfit(scenarios[i], *sim); !why.empty()) {
      throw std::invalid_argument(text("episode ", i, " (scenario ", scenarios[i].name, "): ", why));
    }
    Episode e;
    if (action_ == BatchAction::kForceSetpoint) {
      e.controller = std::make_unique<const PaperController>(paper_controller_params(scenarios[i]));
    }
    e.simulator = std::move(sim);
    if (i == 0) control_every_ = e.simulator->ticks_.control_every;
    episodes_.push_back(std::move(e));
  }
  const Simulator& first = *episodes_[0].simulator;
  with_sensor_model(first.scenario_.sensors.model, [&]<class Sensors>() {
    if (first.plant_.has_lag()) {
      if (first.plant_.ceiling()) {
        engine_ = std::make_unique<LaneEngine<Sensors, true, true>>(*this);
      } else {
        engine_ = std::make_unique<LaneEngine<Sensors, true, false>>(*this);
      }
    } else if (first.plant_.ceiling()) {
      engine_ = std::make_unique<LaneEngine<Sensors, false, true>>(*this);
    } else {
      engine_ = std::make_unique<LaneEngine<Sensors, false, false>>(*this);
    }
  });
}

EpisodeBatch::~EpisodeBatch() = default;

std::string EpisodeBatch::misfit(const Scenario& scenario, const Simulator& simulator) const {
  if (!simulator.plant_.tool_at_cg()) {
    return "vehicle.tool_offset: a batch runs tools at the centre of gravity only (lanes); "
           "run this scenario with quadforce.run(scenario, controller=...)";
  }
  if (action_ == BatchAction::kForceSetpoint && scenario.controller_kind != kPaperControllerKind) {
    return text("controller.kind: force-setpoint actions drive the paper controller, got '",
                scenario.controller_kind, "'");
  }
  if (episodes_.empty() || episodes_[0].simulator.get() == &simulator) return {};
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
  auto sim = std::make_unique<const Simulator>(scenario);
  if (const std::string why = misfit(scenario, *sim); !why.empty()) {
    throw std::invalid_argument(text("episode ", i, " (scenario ", scenario.name, "): ", why));
  }
  std::unique_ptr<const PaperController> controller;
  if (action_ == BatchAction::kForceSetpoint) {
    controller = std::make_unique<const PaperController>(paper_controller_params(scenario));
  }
  episodes_[i].simulator = std::move(sim);
  episodes_[i].controller = std::move(controller);
  engine_->restart(i);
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
