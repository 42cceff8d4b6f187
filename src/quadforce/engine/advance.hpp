// The engine's tick, written once: the stages every run does at every physics tick k, and the
// one loop (advance) that runs them over a range of ticks, for one episode (L = double) or up to
// four in SIMD lanes (L = Lanes4), driven by a whole run (engine/run_loops.cpp: the CLI, sweeps,
// tune) or one control period at a time from outside (engine/episode_batch.cpp: Python's
// Simulator and VectorEnv).
//
//   sense     the true attitude and contact at t_k (rotation, Euler angles, contact wrench)
//   control   at a control tick: the sensors measure (sim/sensors.hpp), the references are
//             evaluated, the control policy computes rotor thrust commands
//   actuate   the commands pass the thrust limits and are held until the next control tick
//   observe   what the driver attached (engine/observers.hpp): metrics, trajectory samples
//   integrate one RK4 step to t_k+1 with the held command, then the envelope test
//
// (observe comes before integrate: the sample of t_k shows the state at t_k and the command that
// acts from t_k on.) The data split follows MuJoCo's mjModel/mjData: EpisodeModel holds what no
// tick changes, EpisodeState everything a tick changes, lane i of each the episode of lane i.
// Per lane, in scalars, runs only what has no lane form: the reference schedules, atan2 and
// asin, the metrics' end windows, and the naming of a divergence. So each lane gives exactly the
// bits of its episode run alone: the same templates, in the same order.
//
// Where a feature goes (files touched; the engine itself changes for none of them):
//   a stateful sensor model: 3 files. sim/sensors.hpp (its class: State, sample, measure,
//     force_reading; its enum value, parameters and with_sensor_model's case),
//     io/scenario_schema.cpp (its keys), kinds/scenario_check.cpp (its checks across keys).
//     sampled_force went in so, beside this file's one-time wiring of the stage.
//   a controller kind with parameters: its own file (a Controller, a factory and a
//     ControllerParamTable, given to register_controller), none outside it
//     (examples/feedforward_controller). To run in lanes, the same file adds a Law and its
//     CompiledLawOf (kinds/paper_kind.cpp).
//   a control policy for a driver (an action's form): a class with update() and
//     kNonFiniteCause beside that driver (engine/batch_engine.hpp's ThrustActions).
//   a metric that folds a signal of every tick (largest, smallest, last, RMS): 2 sites in
//     sim/metrics.hpp, its RunSummary field and its entry in kTickMetrics (name, unit, line,
//     reduction, signal of the TickView). Tried with min_z_m (the lowest altitude): summary.json,
//     a sweep's results.csv (lanes) and a run (alone) showed it with no other source change;
//     the tests that pin the metric list (tests/sweep/execute_test.cpp, tests/cli/cli_test.cpp)
//     and docs/outputs.md's row follow. A metric with a rule of its own (events, the end
//     windows) is written into LaneMetrics (field, each_field, add) or MetricsAccumulator,
//     finish and metrics.cpp's kRuledBefore: 2 files, 5 to 6 sites.
//   a trajectory column: 1 file when its value is in a Sample: its row in
//     io/trajectory_columns.hpp. Tried with tau_z (the contact torque about body z): it built
//     with no other source change, and the tests that pin the format (header, row bytes,
//     memory estimates: six files in tests/io, tests/cli, tests/python) failed until told. A
//     value not yet in a Sample adds its field (engine/simulator.hpp) and its line in Samples
//     (engine/observers.hpp): 3 files.
//
// Private to the library (it names the lanes' kernel): the drivers (engine/run_episodes.hpp,
// engine/batch_engine.hpp) and a kind's compiled law (engine/compiled_law_of.hpp) include it,
// and each loop is compiled once per instruction set.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "quadforce/engine/simulator.hpp"
#include "quadforce/lanes/rk4_kernel.hpp"
#include "quadforce/sim/envelope.hpp"
#include "quadforce/sim/metrics.hpp"
#include "quadforce/sim/references.hpp"
#include "quadforce/sim/sensors.hpp"

// A stage is a lambda of the loop, inlined into it: the loop's state stays in registers.
#define QUADFORCE_STAGE __attribute__((always_inline))

namespace quadforce::engine {

using batch_detail::ContactBranch;

using quadforce::ReferenceSignals;

/// The sense stage's truth at one tick, per lane: what every tick needs (the rest of the state
/// is read from the flat state itself).
template <class L>
struct TickTruth {
  RotationEntries<L> R;  ///< entries of R_WB
  EulerAngles<L> euler;  ///< yaw unwrapped
  ContactWrench<L> contact;  ///< penetration, normal force, world force, body torque
};

/// What no tick changes, lane i episode i's (mjModel).
template <class L>
struct EpisodeModel {
  PlantCoefficients<L> plant;
  EnvelopeLimits<L> envelope;
  L last_tick;  ///< each lane's tick of its duration (physics_steps), a whole number
};

/// What a tick changes, lane i episode i's (mjData): one type for every driver. Only numbers
/// of the lane type, so that a lane of it can be copied or zeroed (lanes/lanes4.hpp).
template <class L, bool kLagV, class SensorsT>
struct EpisodeState {
  static constexpr bool kLag = kLagV;
  using Sensors = SensorsT;
  FlatState<L, kLag> x{};
  L command[4] = {};      ///< saturated rotor command (N), held between control updates
  L held_U[4] = {};       ///< its rotor wrench, for RK4 without lag
  Mask<L> saturated{};    ///< lanes whose held command the thrust limits clip
  YawUnwrapper<L> yaw{L{}};
  TickTruth<L> truth{};   ///< the sense stage's at the current tick
  ReferenceSignals<L> reference{};  ///< of the last control update
  FrictionAnchors<L> friction{};    ///< the friction anchors, held over each step
  L tick{};               ///< physics ticks since the episode's start (whole numbers)
  L t_s{};                ///< the time of `tick` (s)
  /// The sensor model's memory (its samples in flight); nothing for ideal sensors.
  [[no_unique_address]] typename SensorsT::template State<L> sensor{};
};

/// Who the lanes are: what is per episode but not numbers of the lane type.
template <std::size_t kLanes>
struct LaneSet {
  std::size_t n = 0;  ///< lanes that hold an episode (the rest repeat lane 0; nothing reads them)
  std::array<const Simulator*, kLanes> simulator{};   ///< names a divergence
  std::array<ReferenceTracker*, kLanes> references{};  ///< each lane's schedules
  std::array<bool, kLanes> running{};  ///< the lanes that advance; a lane that ends is cleared
};

/// The loop's fixed choices: sensor model, lane type, motor lag, contact branch. kBranch
/// kCeiling or kGeneral: a plain loop (the tool at the centre of gravity, its contact branch
/// compiled alone: every lane a ceiling, or none); kPerCall: one episode (double) with the
/// plant's tool and a sink possible, the branch chosen at each call.
template <class SensorsT, class LT, bool kLagV, ContactBranch kBranchV>
struct Loop {
  using Sensors = SensorsT;
  using L = LT;
  static constexpr bool kLag = kLagV;
  static constexpr ContactBranch kBranch = kBranchV;
  static constexpr bool kPlain = kBranchV != ContactBranch::kPerCall;
  static constexpr std::size_t kLanes = kLanesOf<LT>;
  static_assert(kPlain || !kIsLanes<LT>, "lanes run the plain loop only");
  using State = EpisodeState<LT, kLagV, SensorsT>;
  using Lanes = LaneSet<kLanes>;
};

/// The control stage's true state, as the sensors see it (they measure it at the call site).
template <class L, std::size_t n>
[[gnu::always_inline]] inline SensedState<L> true_state(const std::array<L, n>& x,
                                                        const TickTruth<L>& truth) {
  const EulerRates<L> rates = euler_rates_from_row(truth.R.r20, truth.R.r21, truth.R.r22, x[10],
                                                   x[11], x[12]);
  SensedState<L> s;
  s.state = x.data();
  s.roll_rad = truth.euler.roll_rad;
  s.pitch_rad = truth.euler.pitch_rad;
  s.yaw_rad = truth.euler.yaw_rad;
  s.roll_rate_rad_s = rates.roll_rad_s;
  s.pitch_rate_rad_s = rates.pitch_rad_s;
  s.yaw_rate_rad_s = rates.yaw_rad_s;
  s.cos_roll_cos_pitch = truth.R.r22;
  s.f_contact_N = truth.contact.normal_force_N;
  for (int i = 0; i < 3; ++i) {
    s.force_W_N[i] = truth.contact.force_normal_W_N[i] + truth.contact.force_tangential_W_N[i];
    s.torque_B_Nm[i] = truth.contact.torque_B_Nm[i];
  }
  return s;
}

/// Lane `lane` of the measurement m as the measured part of a ControllerInput (the plain form
/// a Controller is given); its time and references are left as they are.
template <class L>
[[gnu::always_inline]] inline void measured_input(const SensedState<L>& m, std::size_t lane,
                                                  ControllerInput& in) {
  for (int i = 0; i < 3; ++i) {
    in.p_W_m[i] = lane_value(m.state[i], lane);
    in.v_W_m_s[i] = lane_value(m.state[3 + i], lane);
    in.w_B_rad_s[i] = lane_value(m.state[10 + i], lane);
    in.force_W_N[i] = lane_value(m.force_W_N[i], lane);
    in.torque_B_Nm[i] = lane_value(m.torque_B_Nm[i], lane);
  }
  for (int i = 0; i < 4; ++i) in.q_WB[i] = lane_value(m.state[6 + i], lane);
  in.roll_rad = lane_value(m.roll_rad, lane);
  in.pitch_rad = lane_value(m.pitch_rad, lane);
  in.yaw_rad = lane_value(m.yaw_rad, lane);
  in.roll_rate_rad_s = lane_value(m.roll_rate_rad_s, lane);
  in.pitch_rate_rad_s = lane_value(m.pitch_rate_rad_s, lane);
  in.yaw_rate_rad_s = lane_value(m.yaw_rate_rad_s, lane);
  in.cos_roll_cos_pitch = lane_value(m.cos_roll_cos_pitch, lane);
  in.f_contact_N = lane_value(m.f_contact_N, lane);
}

/// The time of tick k (s), as Simulator::time_of computes it, lane by lane: k / rate when
/// rate (ticks per second) is a whole number, else k dt.
template <class L>
[[gnu::always_inline]] inline L time_of(const L& k, double rate, double dt_s) {
  return rate > 0.0 ? L(k / broadcast<L>(rate)) : L(k * broadcast<L>(dt_s));
}

/// Lane `lane`'s held command (N).
template <class L>
inline Vec4 held_command(const L (&command)[4], std::size_t lane) {
  return Vec4(lane_value(command[0], lane), lane_value(command[1], lane),
              lane_value(command[2], lane), lane_value(command[3], lane));
}

/// The sense stage at state x; `yaw` unwraps; the friction anchors move to the state
/// (update_friction_anchors_at) before the contact is taken with them. `lone`: the one
/// episode's plant (kPerCall loops: its tool and which planes touch at it).
template <class C>
[[gnu::always_inline]] inline TickTruth<typename C::L> sense(
    const EpisodeModel<typename C::L>& model, const FlatState<typename C::L, C::kLag>& x,
    YawUnwrapper<typename C::L>& yaw, FrictionAnchors<typename C::L>& friction,
    const Plant& lone) {
  using L = typename C::L;
  TickTruth<L> truth;
  truth.R = rotation_entries(x[6], x[7], x[8], x[9]);
  truth.euler = euler_from_entries(truth.R);
  truth.euler.yaw_rad = yaw.update(truth.euler.yaw_rad);
  const L z_W_in_B[3] = {truth.R.r20, truth.R.r21, truth.R.r22};
  const PlantCoefficients<L>& plant = model.plant;
  const FrictionAnchors<L>* const none = nullptr;  // the ceiling branch has no friction
  // The general branch: friction, further planes (the ceiling branch has neither).
  const auto general = [&](const ToolOffset& tool, unsigned tool_planes) QUADFORCE_STAGE {
    update_friction_anchors_at(plant, tool, tool_planes, x, z_W_in_B, friction);
    return environment_wrench<false>(plant, tool, tool_planes, x, z_W_in_B, &friction);
  };
  if constexpr (C::kBranch == ContactBranch::kPerCall) {
    const ToolOffset& tool = lone.tool();
    truth.contact = is_plain_ceiling(plant)
                        ? environment_wrench<true>(plant, tool, 0u, x, z_W_in_B, none)
                        : general(tool, lone.tool_planes());
  } else if constexpr (C::kBranch == ContactBranch::kCeiling) {
    (void)lone;
    (void)friction;
    truth.contact = environment_wrench<true>(plant, ToolOffset{}, 0u, x, z_W_in_B, none);
  } else {
    (void)lone;
    truth.contact = general(ToolOffset{}, 0u);
  }
  return truth;
}

/// The tick's truth `now` into `held`, the episode's (s.truth). A ceiling loop has no further
/// planes: their part of the contact, set when the loop starts, never changes, and is not
/// stored again at every tick (18 numbers a tick: 0.7 % of the 4 lanes' instructions).
template <class C>
[[gnu::always_inline]] inline void hold_truth(TickTruth<typename C::L>& held,
                                              const TickTruth<typename C::L>& now) {
  if constexpr (C::kBranch == ContactBranch::kCeiling) {
    held.R = now.R;
    held.euler = now.euler;
    ContactWrench<typename C::L>& c = held.contact;
    c.penetration_m = now.contact.penetration_m;
    c.normal_force_N = now.contact.normal_force_N;
    for (int k = 0; k < 3; ++k) {
      c.force_normal_W_N[k] = now.contact.force_normal_W_N[k];
      c.force_tangential_W_N[k] = now.contact.force_tangential_W_N[k];
      c.torque_B_Nm[k] = now.contact.torque_B_Nm[k];
    }
  } else {
    held = now;
  }
}

/// The sensor model samples the truth of s's tick (stateful models only).
template <class C>
[[gnu::always_inline]] inline void sample_sensors(typename C::State& s, const SensorPlan& plan) {
  if constexpr (C::Sensors::kStateful) {
    C::Sensors::sample(s.sensor, true_state<typename C::L>(s.x, s.truth), s.tick, plan);
  } else {
    (void)s;
    (void)plan;
  }
}

/// Why a lane ended, for the driver's on_end(lane, how, divergence or null).
enum class LaneEnd { kDuration, kDiverged };

/// Runs the tick from the state s (every running lane at a control tick, its truth sensed) on
/// the running lanes of `lanes`, until none runs, or (kPause) until the next control tick after
/// at least one tick: there the driver gives the next commands (a lane at its last tick then
/// ends without a last control update). A whole run (no pause) ends each lane at its last tick
/// after that tick's control update and observation. on_end(lane, LaneEnd, const
/// SimulationDiverged*, tick) is called once per lane that ends, at the tick it ends, with s at
/// that tick. `control` computes rotor commands (update(t, measurement, references, dt, rotor,
/// record) and kNonFiniteCause; it may change the references, as a force set-point does);
/// `observer` sees every tick (engine/observers.hpp).
template <class C, bool kPause, class Control, class Observer, class OnEnd>
[[gnu::always_inline]] inline void advance(const EpisodeModel<typename C::L>& model,
                                           typename C::State& s, typename C::Lanes& lanes,
                                           Control& control, Observer& observer, OnEnd&& on_end) {
  using L = typename C::L;
  constexpr std::size_t kLanes = C::kLanes;
  const Simulator& first = *lanes.simulator[0];
  const Plant& lone = first.plant();
  const double dt = first.scenario().time.physics_dt_s;
  const double rate = first.ticks_per_second();
  const double control_dt = first.scenario().time.control_dt_s;
  const long long control_every = first.ticks().control_every;
  const SensorPlan plan = SensorPlan::of(first.scenario().sensors, dt);
  const bool tool_at_cg = C::kPlain || lone.tool_at_cg();
  ControllerOutput* const record = observer.record();

  const auto running = [&] {
    if constexpr (kLanes == 1) return lanes.running[0];
    bool any_lane = false;
    for (std::size_t i = 0; i < lanes.n; ++i) any_lane = any_lane || lanes.running[i];
    return any_lane;
  };
  const auto end = [&](std::size_t i, LaneEnd how, const SimulationDiverged* why) {
    lanes.running[i] = false;
    on_end(i, how, why, static_cast<long long>(lane_value(s.tick, i)));
  };
  // Lanes at their last tick end there.
  const auto end_at_duration = [&](const Mask<L>& last) {
    for (std::size_t i = 0; i < lanes.n; ++i) {
      if (lanes.running[i] && lane_value(last, i) != 0) end(i, LaneEnd::kDuration, nullptr);
    }
  };

  // Lane `lane`'s references: the schedules at its time, written into the lanes only when they
  // may have moved (the lanes keep them from update to update; a control policy may change
  // force_N, and then writes it at every update).
  const auto scheduled = [&](std::size_t lane) QUADFORCE_STAGE -> const ReferencesAt& {
    ReferenceTracker& tracker = *lanes.references[lane];
    const ReferencesAt& r = tracker.at(lane_value(s.t_s, lane));
    if (!tracker.take_moved()) return r;
    set_lane(s.reference.z_m, lane, r.z_m);
    set_lane(s.reference.roll_rad, lane, r.roll_rad);
    set_lane(s.reference.pitch_rad, lane, r.pitch_rad);
    set_lane(s.reference.yaw_rad, lane, r.yaw_rad);
    set_lane(s.reference.force_N, lane, r.force_N);
    set_lane(s.reference.x_m, lane, r.x_m);
    set_lane(s.reference.y_m, lane, r.y_m);
    return r;
  };

  // The stages, in the order a tick runs them (sense ends the tick: s holds the next one's).
  const auto control_update = [&](L (&rotor)[4]) QUADFORCE_STAGE {
    const SensedState<L> truth = true_state<L>(s.x, s.truth);
    // A reference: ideal sensors hand the truth itself over, without a copy.
    const auto& measured = C::Sensors::measure(s.sensor, truth, s.tick, plan);
    for (std::size_t lane = 0; lane < kLanes; ++lane) {
      const ReferencesAt& r = scheduled(lane);
      if (record != nullptr) observer.on_references(lane, r);
    }
    control.update(s.t_s, measured, s.reference, control_dt, rotor, record);
  };
  const auto actuate = [&](const L (&rotor)[4]) QUADFORCE_STAGE {
    const Mask<L> finite = ((rotor[0] - rotor[0]) + (rotor[1] - rotor[1]) +
                            (rotor[2] - rotor[2]) + (rotor[3] - rotor[3])) == broadcast<L>(0.0);
    if (!all(finite)) {
      for (std::size_t i = 0; i < lanes.n; ++i) {
        if (!lanes.running[i] || lane_value(finite, i) != 0) continue;
        const SimulationDiverged d(lane_value(s.t_s, i), Control::kNonFiniteCause);
        end(i, LaneEnd::kDiverged, &d);
      }
    }
    for (std::size_t j = 0; j < 4; ++j) s.command[j] = saturated_thrust(model.plant, rotor[j]);
    // Clipped exactly where a command lies outside [thrust_min, thrust_max].
    if constexpr (kIsLanes<L>) {
      s.saturated = (rotor[0] != s.command[0]) | (rotor[1] != s.command[1]) |
                    (rotor[2] != s.command[2]) | (rotor[3] != s.command[3]);
    } else {
      s.saturated = rotor[0] != s.command[0] || rotor[1] != s.command[1] ||
                    rotor[2] != s.command[2] || rotor[3] != s.command[3];
    }
    // Without lag the command acts at once; with lag the motors start at the first command.
    if constexpr (C::kLag) {
      const Mask<L> start = s.tick == broadcast<L>(0.0);
      if (any(start)) {
        for (std::size_t lane = 0; lane < kLanes; ++lane) {
          if (lane_value(start, lane) == 0) continue;
          for (std::size_t j = 0; j < 4; ++j) set_lane(s.x[13 + j], lane, lane_value(s.command[j], lane));
        }
      }
    } else {
      rotor_wrench(model.plant, s.command, s.held_U);
    }
  };
  const auto integrate = [&]() QUADFORCE_STAGE {
    if (tool_at_cg) [[likely]] {
      s.x = batch_detail::rk4_lane_step<L, C::kLag, C::kBranch>(model.plant, s.x, s.command,
                                                                s.held_U, dt, &s.friction);
    } else if constexpr (!C::kPlain) {
      const Vec4 F = held_command(s.command, 0);
      s.x = Plant::flatten<C::kLag>(
          lone.rk4_step(batch_detail::lane_of<L, C::kLag>(s.x, 0, F), F, dt, &s.friction));
    }
    s.tick = s.tick + broadcast<L>(1.0);
    s.t_s = time_of(s.tick, rate, dt);
    const L* thrust = s.command;
    if constexpr (C::kLag) thrust = &s.x[13];
    const Mask<L> inside = episode::inside_envelope(
        model.envelope, episode::StateView<L>{&s.x[0], &s.x[3], &s.x[6], &s.x[10], thrust});
    hold_truth<C>(s.truth, sense<C>(model, s.x, s.yaw, s.friction, lone));
    sample_sensors<C>(s, plan);
    if (!all(inside)) {
      for (std::size_t i = 0; i < lanes.n; ++i) {
        if (!lanes.running[i] || lane_value(inside, i) != 0) continue;
        try {
          lanes.simulator[i]->throw_diverged(
              batch_detail::lane_of<L, C::kLag>(s.x, i, held_command(s.command, i)),
              lane_value(s.t_s, i));
        } catch (const SimulationDiverged& d) {
          end(i, LaneEnd::kDiverged, &d);
        }
      }
    }
  };

  for (long long phase = 0, ticks = 0;; ++ticks) {
    const Mask<L> last = s.tick == model.last_tick;
    if (phase == 0) {
      if constexpr (kPause) {
        if (ticks > 0) {
          // Lanes at their last tick end here with no control update (the others wait for
          // their next command); their last tick is observed with the references of its time.
          if (any(last)) [[unlikely]] {
            for (std::size_t i = 0; i < lanes.n; ++i) {
              if (lanes.running[i] && lane_value(last, i) != 0) scheduled(i);
            }
            control.adjust_references(s.reference);
            observer.observe_lanes(s, lanes, last);
            end_at_duration(last);
          }
          return;
        }
      }
      L rotor[4];
      control_update(rotor);
      actuate(rotor);
      if (!running()) return;
    }
    observer.observe(s, lanes);
    if (any(last)) [[unlikely]] {
      end_at_duration(last);
      if (!running()) return;
    }
    integrate();
    if (!running()) return;
    phase = phase + 1 == control_every ? 0 : phase + 1;
  }
}

/// What a control update shows of a command that comes without logged signals (a Controller
/// that logs none, or rotor thrusts given as the action): nothing but z_cmd = z_ref until the
/// command is written, then (bare_output_wrench) the wrench `mixer` makes of it, unless given.
inline void start_bare_output(ControllerOutput& out, double z_ref_m) {
  out = ControllerOutput{};
  out.z_cmd_m = z_ref_m;
}
inline void bare_output_wrench(ControllerOutput& out, const RotorMixer& mixer) {
  if (!std::isnan(out.U[0])) return;  // given by the controller
  const Vec4 U = mixer.wrench(Vec4(out.rotor_thrust_N[0], out.rotor_thrust_N[1],
                                   out.rotor_thrust_N[2], out.rotor_thrust_N[3]));
  for (int i = 0; i < 4; ++i) out.U[i] = U[i];
}

/// A control policy over any Controller, one episode, through its virtual update (already
/// reset by the caller).
class VirtualController {
 public:
  static constexpr const char* kNonFiniteCause = "the controller produced a non-finite rotor command";

  VirtualController(Controller& controller, const RotorMixer& mixer)
      : controller_(controller), mixer_(mixer) {}

  void update(double t_s, const SensedState<double>& m, ReferenceSignals<double>& r,
              double dt_s, double (&rotor)[4], ControllerOutput* record) {
    ControllerInput in;
    in.t_s = t_s;
    measured_input(m, 0, in);
    set_references(r, in);
    ControllerOutput& out = record != nullptr ? *record : out_;
    start_bare_output(out, r.z_m);
    controller_.update(in, dt_s, out);
    bare_output_wrench(out, mixer_);
    for (int i = 0; i < 4; ++i) rotor[i] = out.rotor_thrust_N[i];
  }

 private:
  Controller& controller_;
  const RotorMixer& mixer_;
  ControllerOutput out_;
};

/// What a compiled law's update gives, per lane (engine/compiled_law.hpp): the rotor commands,
/// the wrench U they are meant to make, and a force loop's logged signals (a law without one
/// gives z_cmd = z_ref, z_c = 0, not engaged).
template <class L>
struct LawOutput {
  L rotor_N[4];
  L U[4];
  L z_c_m, z_cmd_m;
  Mask<L> engaged;
};

/// What a trajectory sample shows of lane `lane` of a law's update.
template <class L>
void record_law_output(const LawOutput<L>& o, std::size_t lane, ControllerOutput& record) {
  for (int i = 0; i < 4; ++i) {
    record.rotor_thrust_N[i] = lane_value(o.rotor_N[i], lane);
    record.U[i] = lane_value(o.U[i], lane);
  }
  record.z_c_m = lane_value(o.z_c_m, lane);
  record.z_cmd_m = lane_value(o.z_cmd_m, lane);
  record.force_control_engaged = lane_value(o.engaged, lane) != 0;
}

/// A compiled law as a control policy, one lane per episode. Law: Coefficients<T> and
/// Memory<T> (structs made only of T), Structure (the same in every lane), and
/// update(coefficients, structure, memory, t, measurement, references, dt) -> LawOutput<L>.
/// The law's memory lives in the policy, from tick to tick in registers.
template <class Law, class L>
class InlineLaw {
 public:
  static constexpr const char* kNonFiniteCause = "the controller produced a non-finite rotor command";

  InlineLaw(const typename Law::template Coefficients<L>& coefficients,
            const typename Law::Structure& structure)
      : law_(coefficients), structure_(structure) {}

  /// One update at each lane's time t_s; `record`, if not null, gets what a trajectory sample
  /// shows of it (one lane only).
  [[gnu::always_inline]] void update(const L& t_s, const SensedState<L>& m,
                                     ReferenceSignals<L>& r, double dt_s, L (&rotor)[4],
                                     ControllerOutput* record) {
    const LawOutput<L> o = Law::update(law_, structure_, memory_, t_s, m, r, dt_s);
    for (int i = 0; i < 4; ++i) rotor[i] = o.rotor_N[i];
    if constexpr (!kIsLanes<L>) {
      if (record != nullptr) record_law_output(o, 0, *record);
    } else {
      (void)record;
    }
  }

 private:
  const typename Law::template Coefficients<L> law_;
  const typename Law::Structure structure_;
  typename Law::template Memory<L> memory_{};
};

}  // namespace quadforce::engine

#undef QUADFORCE_STAGE
