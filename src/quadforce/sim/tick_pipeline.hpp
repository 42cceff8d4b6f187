// The tick pipeline: what every run does at every physics tick k, written once on the number
// type L (double for one episode, Lanes4 for up to four in SIMD lanes):
//
//   sense     the true attitude and contact at t_k (rotation, Euler angles, contact wrench)
//   control   at a control tick: the sensors measure (sim/sensors.hpp), the references are
//             evaluated, the controller computes rotor thrust commands
//   actuate   the commands pass the thrust limits and are held until the next control tick
//   observe   the metrics (every tick) and the trajectory sample (every output tick) of t_k
//   integrate one RK4 step to t_k+1 with the held command, then the envelope test
//
// (observe comes before integrate: the sample of t_k shows the state at t_k and the command that
// acts from t_k on.) Per lane, in scalars, runs only what has no lane form: the reference
// schedules, atan2 and asin, the metrics, and the naming of a divergence. So each lane gives
// exactly the bits of its episode run alone: the same templates, in the same order.
//
// Private to the library (it names the lanes' kernel): lanes/dispatch.cpp includes it and
// compiles each loop once per instruction set.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "quadforce/lanes/rk4_kernel.hpp"
#include "quadforce/sim/envelope.hpp"
#include "quadforce/sim/metrics.hpp"
#include "quadforce/sim/sensors.hpp"
#include "quadforce/sim/simulator.hpp"

// A stage is a lambda of the loop, inlined into it: the loop's state stays in registers.
#define QUADFORCE_STAGE __attribute__((always_inline))

namespace quadforce {
namespace pipeline {

/// The references of one control update, per lane.
template <class L>
struct ReferenceSignals {
  L z_m, roll_rad, pitch_rad, yaw_rad;
  L force_N;  ///< desired contact force f_d (N)
};

/// The sense stage's truth at one tick, per lane: what every tick needs (the rest of the state
/// is read from the flat state itself).
template <class L>
struct TickTruth {
  RotationEntries<L> R;  ///< entries of R_WB
  EulerAngles<L> euler;  ///< yaw unwrapped
  ContactWrench<L> contact;  ///< penetration, normal force, world force, body torque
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

/// The paper's controller with its law inline, one lane per controller: the law's memory lives
/// here, from tick to tick in registers (the controllers' own memory is not advanced).
template <class L>
class InlinePaperLaw {
 public:
  explicit InlinePaperLaw(const std::array<const PaperController*, kLanesOf<L>>& controllers)
      : law_(gather_lanes<ClosedLoopCoefficients, L>(
            controllers, [](const PaperController& c) -> auto& { return c.coefficients(); })),
        structure_(controllers[0]->structure()) {}

  /// One update at t_s; `record`, if not null, gets what a trajectory sample shows of it (one
  /// lane only).
  [[gnu::always_inline]] void update(double t_s, const SensedState<L>& m,
                                     const ReferenceSignals<L>& r, double dt_s, L (&rotor)[4],
                                     ControllerOutput* record) {
    const FlightSignals<L> s{r.z_m,       r.roll_rad,          r.pitch_rad,
                             r.yaw_rad,   m.state[2],          m.state[5],
                             m.roll_rad,  m.pitch_rad,         m.yaw_rad,
                             m.roll_rate_rad_s, m.pitch_rate_rad_s, m.yaw_rate_rad_s,
                             m.cos_roll_cos_pitch};
    const ClosedLoopOutput<L> o =
        closed_loop_law(law_, structure_, memory_, t_s, s, m.f_contact_N, r.force_N, dt_s);
    for (int i = 0; i < 4; ++i) rotor[i] = o.flight.rotor_forces_N[i];
    if constexpr (!kIsLanes<L>) {
      if (record != nullptr) {
        for (int i = 0; i < 4; ++i) {
          record->rotor_thrust_N[i] = o.flight.rotor_forces_N[i];
          record->U[i] = o.flight.U[i];
        }
        record->z_c_m = o.force.z_c_m;
        record->z_cmd_m = o.force.z_cmd_m;
        record->force_control_engaged = o.force.engaged;
      }
    } else {
      (void)record;
    }
  }

 private:
  const ClosedLoopCoefficients<L> law_;
  const ClosedLoopStructure structure_;
  ClosedLoopMemory<L> memory_{};
};

/// Any controller of one episode, through its virtual update (already reset by the caller).
class VirtualController {
 public:
  VirtualController(Controller& controller, const RotorMixer& mixer)
      : controller_(controller), mixer_(mixer) {}

  void update(double t_s, const SensedState<double>& m, const ReferenceSignals<double>& r,
              double dt_s, double (&rotor)[4], ControllerOutput* record) {
    ControllerInput in;
    in.t_s = t_s;
    measured_input(m, 0, in);
    in.z_ref_m = r.z_m;
    in.roll_ref_rad = r.roll_rad;
    in.pitch_ref_rad = r.pitch_rad;
    in.yaw_ref_rad = r.yaw_rad;
    in.f_desired_N = r.force_N;
    ControllerOutput& out = record != nullptr ? *record : out_;
    out = ControllerOutput{};  // what a controller without the logged signals shows
    out.z_cmd_m = r.z_m;
    controller_.update(in, dt_s, out);
    if (std::isnan(out.U[0])) {  // not given: the wrench the commands produce
      const Vec4 U = mixer_.wrench(Vec4(out.rotor_thrust_N[0], out.rotor_thrust_N[1],
                                        out.rotor_thrust_N[2], out.rotor_thrust_N[3]));
      for (int i = 0; i < 4; ++i) out.U[i] = U[i];
    }
    for (int i = 0; i < 4; ++i) rotor[i] = out.rotor_thrust_N[i];
  }

 private:
  Controller& controller_;
  const RotorMixer& mixer_;
  ControllerOutput out_;
};

}  // namespace pipeline

template <class Sensors, class L, bool kLag, bool kPlain, bool kCeiling, class Control>
[[gnu::always_inline]] inline void Simulator::run_loop(
    std::span<const Simulator* const> simulations, Control& control, SampleSink* sink,
    std::span<BatchRunResult> results) {
  constexpr std::size_t kLanes = kLanesOf<L>;
  // At most kLanes (run_batch checks): the bound also spares GCC a false overflow warning.
  const std::size_t n = std::min(simulations.size(), kLanes);
  // Lanes beyond n repeat lane 0: they run, and nothing reads them.
  std::array<const Simulator*, kLanes> sim;
  std::array<const Plant*, kLanes> plants;
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    sim[lane] = simulations[lane < n ? lane : 0];
    plants[lane] = &sim[lane]->plant_;
  }
  const Simulator& first = *sim[0];
  const PlantCoefficients<L> plant =
      gather_lanes<PlantCoefficients, L>(plants, [](const Plant& p) -> auto& { return p.coefficients(); });
  const EnvelopeLimits<L> envelope =
      gather_lanes<EnvelopeLimits, L>(sim, [](const Simulator& s) -> auto& { return s.envelope_; });
  // kPlain: the tool at the centre of gravity and no output, the only case of lanes
  // (batches_with) and of most lone runs. Its loop holds no call but libm's and the schedules'
  // (around a call every vector register is caller-saved).
  static_assert(kPlain || !kIsLanes<L>, "lanes run the plain loop only");
  static_assert(kPlain || !kCeiling, "only plain loops fix the contact law's branch");
  // The contact law's branch: fixed in a plain loop (every lane a ceiling, or not), else chosen
  // at each call.
  constexpr batch_detail::ContactBranch kBranch =
      !kPlain ? batch_detail::ContactBranch::kPerCall
              : (kCeiling ? batch_detail::ContactBranch::kCeiling
                          : batch_detail::ContactBranch::kGeneral);
  const bool tool_at_cg = kPlain || first.plant_.tool_at_cg();

  // Every lane's metrics, kept up to its divergence; a lane runs while it is active. The
  // every-tick part in lane form (all lanes at once), the rest per lane.
  episode::LaneMetrics<L> hot;
  std::array<std::optional<episode::MetricsAccumulator>, kLanes> metrics;
  std::array<bool, kLanes> active{};
  // Lane i diverged: it stops, its metrics and the `steps` RK4 steps it took kept.
  const auto stop = [&](std::size_t i, const SimulationDiverged& d, long long steps) {
    results[i].diverged = d;
    RunSummary& r = results[i].summary;
    r = metrics[i]->finish(steps, false, hot.lane(i));
    r.status = EpisodeStatus::kDiverged;
    r.diverged_time_s = d.time_s();
    r.diverged_cause = d.cause();
    active[i] = false;
  };
  const auto running = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      if (active[i]) return true;
    }
    return false;
  };
  std::array<VehicleState, kLanes> initial;
  L initial_yaw;
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    initial[lane] = sim[lane]->initial_state();
    set_lane(initial_yaw, lane, sim[lane]->scenario_.initial.attitude.yaw_rad);
  }
  // Lanes beyond n take lane 0's parameters (they repeat it).
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    set_lane(hot.band, lane, sim[lane]->scenario_.metrics.force_band);
    set_lane(hot.impact_window_s, lane, sim[lane]->scenario_.metrics.impact_window_s);
  }
  double end_windows_start_s = std::numeric_limits<double>::infinity();  // the earliest lane's
  for (std::size_t i = 0; i < n; ++i) {
    const Scenario& scenario = sim[i]->scenario_;
    metrics[i].emplace(scenario.metrics, scenario.time.duration_s, scenario.time.physics_dt_s);
    end_windows_start_s = std::min(end_windows_start_s, metrics[i]->end_windows_start_s());
    active[i] = true;
    try {
      sim[i]->check_envelope(initial[i], 0.0);
    } catch (const SimulationDiverged& d) {
      stop(i, d, 0);
    }
  }
  // Each lane's reference schedules (they point into the lane's scenario: no copy).
  std::array<std::optional<ReferenceTracker>, kLanes> references;
  for (std::size_t lane = 0; lane < kLanes; ++lane) references[lane].emplace(sim[lane]->scenario_.references);

  FlatState<L, kLag> x = batch_detail::pack<L, kLag>(initial);
  L command[4] = {};  // saturated rotor command (N), held between control updates
  Mask<L> saturated{};  // lanes whose held command the thrust limits clip
  L held_U[4] = {};   // its rotor wrench, for RK4 without lag
  pipeline::ReferenceSignals<L> reference{};  // of the last control update
  YawUnwrapper<L> yaw(initial_yaw);
  // Lane i's held command, and lane 0's state as a VehicleState (that command as its thrust
  // without lag).
  const auto held_command = [&](std::size_t i) {
    return Vec4(lane_value(command[0], i), lane_value(command[1], i), lane_value(command[2], i),
                lane_value(command[3], i));
  };
  const auto state_of_lane_0 = [&] {
    return batch_detail::lane_of<L, kLag>(x, 0, held_command(0));
  };
  // What a trajectory sample records (one episode only); its control part is written at the
  // control updates and held in between.
  Sample sample;
  ControllerOutput* const record = !kPlain && sink != nullptr ? &sample.control : nullptr;
  long long next_output = 0;

  const double dt = first.scenario_.time.physics_dt_s;
  const double control_dt = first.scenario_.time.control_dt_s;
  const long long steps = first.ticks_.physics_steps;
  long long next_control = 0;
  double t = first.time_of(0);

  // The stages, in the order a tick runs them.
  const auto sense = [&]() QUADFORCE_STAGE {
    pipeline::TickTruth<L> truth;
    truth.R = rotation_entries(x[6], x[7], x[8], x[9]);
    truth.euler = euler_from_entries(truth.R);
    truth.euler.yaw_rad = yaw.update(truth.euler.yaw_rad);
    const L z_W_in_B[3] = {truth.R.r20, truth.R.r21, truth.R.r22};
    // The tool: at the centre of gravity in plain loops (known when compiling), else the plant's.
    const ToolOffset tool = kPlain ? ToolOffset{} : first.plant_.tool();
    if constexpr (kBranch == batch_detail::ContactBranch::kPerCall) {
      truth.contact = is_ceiling(plant.surface)
                          ? contact_wrench_at<true>(plant.surface, tool, x, z_W_in_B)
                          : contact_wrench_at<false>(plant.surface, tool, x, z_W_in_B);
    } else {
      truth.contact = contact_wrench_at<kCeiling>(plant.surface, tool, x, z_W_in_B);
    }
    return truth;
  };
  const auto control_update = [&](const pipeline::TickTruth<L>& truth, L (&rotor)[4]) QUADFORCE_STAGE {
    const SensedState<L> true_state = pipeline::true_state<L>(x, truth);
    // A reference: ideal sensors hand the truth itself over, without a copy.
    const auto& measured = Sensors::measure(true_state);
    for (std::size_t lane = 0; lane < kLanes; ++lane) {
      const ReferencesAt& r = references[lane]->at(t);
      set_lane(reference.z_m, lane, r.flight.z_m);
      set_lane(reference.roll_rad, lane, r.flight.roll_rad);
      set_lane(reference.pitch_rad, lane, r.flight.pitch_rad);
      set_lane(reference.yaw_rad, lane, r.flight.yaw_rad);
      set_lane(reference.force_N, lane, r.force_N);
      if (record != nullptr) sample.references = r;
    }
    control.update(t, measured, reference, control_dt, rotor, record);
  };
  const auto actuate = [&](long long k, const L (&rotor)[4]) QUADFORCE_STAGE {
    const Mask<L> finite = ((rotor[0] - rotor[0]) + (rotor[1] - rotor[1]) +
                            (rotor[2] - rotor[2]) + (rotor[3] - rotor[3])) == broadcast<L>(0.0);
    if (!all(finite)) {
      for (std::size_t i = 0; i < n; ++i) {
        if (active[i] && !lane_value(finite, i)) {
          stop(i, SimulationDiverged(t, "the controller produced a non-finite rotor command"), k);
        }
      }
    }
    for (int j = 0; j < 4; ++j) command[j] = saturated_thrust(plant, rotor[j]);
    // Clipped exactly where a command lies outside [thrust_min, thrust_max].
    if constexpr (kIsLanes<L>) {
      saturated = (rotor[0] != command[0]) | (rotor[1] != command[1]) |
                  (rotor[2] != command[2]) | (rotor[3] != command[3]);
    } else {
      saturated = rotor[0] != command[0] || rotor[1] != command[1] ||
                  rotor[2] != command[2] || rotor[3] != command[3];
    }
    // Without lag the command acts at once; with lag the motors start at the first command.
    if constexpr (kLag) {
      if (k == 0) {
        for (std::size_t j = 0; j < 4; ++j) x[13 + j] = command[j];
      }
    } else {
      (void)k;
      rotor_wrench(plant, command, held_U);
    }
  };
  const auto observe = [&](long long k, const pipeline::TickTruth<L>& truth) QUADFORCE_STAGE {
    const L cos_tilt = episode::cos_tilt_of(&x[6]);
    const L& f = truth.contact.normal_force_N;
    const Mask<L> outside =
        hot.add(t, f, reference.force_N, truth.contact.penetration_m, cos_tilt, reference.yaw_rad,
                truth.euler.yaw_rad, x[2], saturated);
    // The windows at the end of the run, per lane: one test on the usual path.
    if (t >= end_windows_start_s) [[unlikely]] {
      for (std::size_t i = 0; i < n; ++i) {
        if (!active[i]) continue;
        const double f_i = lane_value(f, i);
        metrics[i]->add_end_windows(t, f_i, f_i - lane_value(reference.force_N, i),
                                    lane_value(outside, i) != 0, lane_value(hot.contact, i) != 0,
                                    lane_value(hot.contact_time_s, i),
                                    lane_value(reference.z_m, i) - lane_value(x[2], i));
      }
    }
    if constexpr (!kPlain) {
      if (sink != nullptr && k == next_output && active[0]) [[unlikely]] {
        next_output += first.ticks_.output_every;
        sample.t_s = t;
        sample.state = state_of_lane_0();
        sample.euler = {truth.euler.roll_rad, truth.euler.pitch_rad, truth.euler.yaw_rad};
        sample.contact = contact_state_of(truth.contact);  // the sense stage's, of this tick
        sample.f_measured_N = sample.contact.normal_force_N;  // ideal force sensor
        sink->on_sample(sample);
      }
    } else {
      (void)k;
    }
  };
  const auto integrate = [&](long long k) QUADFORCE_STAGE {
    if (tool_at_cg) [[likely]] {
      x = batch_detail::rk4_lane_step<L, kLag, kBranch>(plant, x, command, held_U, dt);
    } else if constexpr (!kPlain) {
      x = Plant::flatten<kLag>(first.plant_.rk4_step(state_of_lane_0(), held_command(0), dt));
    }
    t = first.time_of(k + 1);
    const L* thrust = command;
    if constexpr (kLag) thrust = &x[13];
    const Mask<L> inside = episode::inside_envelope(
        envelope, episode::StateView<L>{&x[0], &x[3], &x[6], &x[10], thrust});
    if (!all(inside)) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!active[i] || lane_value(inside, i)) continue;
        try {
          sim[i]->throw_diverged(batch_detail::lane_of<L, kLag>(x, i, held_command(i)), t);
        } catch (const SimulationDiverged& d) {
          stop(i, d, k + 1);
        }
      }
    }
  };

  for (long long k = 0; running(); ++k) {
    const pipeline::TickTruth<L> truth = sense();
    if (k == next_control) {
      next_control += first.ticks_.control_every;
      L rotor[4];
      control_update(truth, rotor);
      actuate(k, rotor);
    }
    observe(k, truth);
    if (k == steps) break;
    integrate(k);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (active[i]) results[i].summary = metrics[i]->finish(steps, true, hot.lane(i));
  }
}

#undef QUADFORCE_STAGE

}  // namespace quadforce
