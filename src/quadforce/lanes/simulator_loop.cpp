// The loop of every run, written once on the number type L: Simulator::run's single episode
// (L = double: any commander, with or without a trajectory sink, any tool offset) and
// Simulator::run_batch's up to four closed-loop episodes without output, one per SIMD lane
// (L = Lanes4, lanes.hpp). The whole tick runs on L: attitude, contact, the closed loop, the
// thrust limits, RK4 and the envelope. Per lane, in scalars, run only what has no lane form:
// the reference schedules, atan2 and asin, the metrics, and the naming of a divergence. So each
// lane gives exactly the bits of its episode run alone: the same templates, in the same order.
#include <algorithm>
#include <array>
#include <optional>

#include "quadforce/lanes/rk4_kernel.hpp"
#include "quadforce/sim/episode_parts.hpp"
#include "quadforce/sim/simulator.hpp"

namespace quadforce {
namespace {

/// What the loop takes from a control update, per lane.
template <class L>
struct ControlStep {
  L rotor_command_N[4];  ///< [F_F, F_B, F_R, F_L] before the thrust limits (N)
  L f_desired_N;         ///< the desired contact force (N), for the metrics
  L yaw_ref_rad;         ///< the scheduled yaw (rad), for the metrics
};

/// The paper's closed loop with its law inline, one lane per commander: the law's memory lives
/// here, from tick to tick in registers (the commanders' own memory is not advanced); their
/// reference schedules are reset and used.
template <class L>
class InlineClosedLoop {
 public:
  explicit InlineClosedLoop(const std::array<ClosedLoopCommander*, kLanesOf<L>>& commanders)
      : commanders_(commanders),
        law_(gather_lanes<ClosedLoopCoefficients, L>(
            commanders, [](const ClosedLoopCommander& c) -> auto& { return c.coefficients(); })),
        structure_(commanders[0]->structure()) {
    for (ClosedLoopCommander* c : commanders_) c->references().reset();
  }

  /// One update at t_s. s carries the measurements and gets the references here, so that no
  /// field is copied before it is set: the loop leaves them unset, since zeroing them at every
  /// update cost the lanes 4 % of their instructions. `record`, if not null, gets what a
  /// trajectory sample shows of the update (one lane only).
  [[gnu::always_inline]] ControlStep<L> update(double t_s, FlightSignals<L>& s,
                                               const L& f_measured_N, double dt_s,
                                               ControlOutputs* record) {
    L f_desired{};
    for (std::size_t lane = 0; lane < kLanesOf<L>; ++lane) {
      const ReferencesAt& r = commanders_[lane]->references().at(t_s);
      set_lane(s.z_ref_m, lane, r.flight.z_m);
      set_lane(s.roll_ref_rad, lane, r.flight.roll_rad);
      set_lane(s.pitch_ref_rad, lane, r.flight.pitch_rad);
      set_lane(s.yaw_ref_rad, lane, r.flight.yaw_rad);
      set_lane(f_desired, lane, r.force_N);
    }
    const ClosedLoopOutput<L> o =
        closed_loop_law(law_, structure_, memory_, t_s, s, f_measured_N, f_desired, dt_s);
    const L* rotor = o.flight.rotor_forces_N;
    if constexpr (!kIsLanes<L>) {
      if (record != nullptr) {
        const FlightLawOutput<double>& f = o.flight;
        record->rotor_command_N = Vec4(f.rotor_forces_N[0], f.rotor_forces_N[1],
                                       f.rotor_forces_N[2], f.rotor_forces_N[3]);
        record->U = Vec4(f.U[0], f.U[1], f.U[2], f.U[3]);
        record->scheduled = {s.z_ref_m, s.roll_ref_rad, s.pitch_ref_rad, s.yaw_ref_rad};
        record->z_c_m = o.force.z_c_m;
        record->z_cmd_m = o.force.z_cmd_m;
        record->f_desired_N = f_desired;
        record->force_control_engaged = o.force.engaged;
      }
    } else {
      (void)record;
    }
    return {{rotor[0], rotor[1], rotor[2], rotor[3]}, f_desired, s.yaw_ref_rad};
  }

 private:
  const std::array<ClosedLoopCommander*, kLanesOf<L>> commanders_;
  const ClosedLoopCoefficients<L> law_;
  const ClosedLoopStructure structure_;
  ClosedLoopMemory<L> memory_{};
};

/// Any commander of one episode, through its virtual update (already reset by the caller).
class VirtualCommander {
 public:
  explicit VirtualCommander(Commander& commander) : commander_(commander) {}

  ControlStep<double> update(double t_s, const FlightSignals<double>& s, double f_measured_N,
                             double dt_s, ControlOutputs* record) {
    ControlInputs in;
    in.t_s = t_s;
    in.flight.z_m = s.z_m;
    in.flight.z_rate_m_s = s.z_rate_m_s;
    in.flight.euler = {s.roll_rad, s.pitch_rad, s.yaw_rad};
    in.flight.euler_rates_rad_s = Vec3(s.roll_rate_rad_s, s.pitch_rate_rad_s, s.yaw_rate_rad_s);
    in.flight.cos_roll_cos_pitch = s.cos_roll_cos_pitch;
    in.f_measured_N = f_measured_N;
    ControlOutputs& out = record != nullptr ? *record : out_;
    commander_.update(in, dt_s, out);
    const Vec4& F = out.rotor_command_N;
    return {{F[0], F[1], F[2], F[3]}, out.f_desired_N, out.scheduled.yaw_rad};
  }

 private:
  Commander& commander_;
  ControlOutputs out_;
};

}  // namespace

template <class L, bool kLag, bool kPlain, class Control>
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
  const bool tool_at_cg = kPlain || first.plant_.tool_at_cg();

  // A lane runs while it has metrics.
  std::array<std::optional<episode::MetricsAccumulator>, kLanes> metrics;
  const auto stop = [&](std::size_t i, const SimulationDiverged& d) {
    results[i].diverged = d;
    metrics[i].reset();
  };
  const auto running = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      if (metrics[i]) return true;
    }
    return false;
  };
  std::array<VehicleState, kLanes> initial;
  L initial_yaw;
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    initial[lane] = sim[lane]->initial_state();
    set_lane(initial_yaw, lane, sim[lane]->scenario_.initial.attitude.yaw_rad);
  }
  for (std::size_t i = 0; i < n; ++i) {
    metrics[i].emplace(sim[i]->scenario_.time.duration_s);
    try {
      sim[i]->check_envelope(initial[i], 0.0);
    } catch (const SimulationDiverged& d) {
      stop(i, d);
    }
  }

  FlatState<L, kLag> x = batch_detail::pack<L, kLag>(initial);
  L command[4] = {};  // saturated rotor command (N), held between control updates
  L held_U[4] = {};   // its rotor wrench, for RK4 without lag
  L f_desired{};      // from the last control update (N)
  L yaw_ref{};        // from the last control update (rad)
  episode::YawUnwrapper<L> yaw(initial_yaw);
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
  ControlOutputs* const record = !kPlain && sink != nullptr ? &sample.control : nullptr;
  long long next_output = 0;

  const double dt = first.scenario_.time.physics_dt_s;
  const double control_dt = first.scenario_.time.control_dt_s;
  const long long steps = first.ticks_.physics_steps;
  long long next_control = 0;
  double t = first.time_of(0);
  for (long long k = 0; running(); ++k) {
    // The tick: attitude, contact, control, metrics, output.
    const RotationEntries<L> R = rotation_entries(x[6], x[7], x[8], x[9]);
    EulerAngles<L> euler = euler_from_entries(R);
    euler.yaw_rad = yaw.update(euler.yaw_rad);
    L f_contact{};
    L penetration_m{};
    if (tool_at_cg) [[likely]] {
      const L z_W_in_B[3] = {R.r20, R.r21, R.r22};
      const ContactWrench<L> w =
          normal_is_vertical(plant.surface)
              ? contact_wrench_at<true>(plant.surface, ToolOffset{}, x, z_W_in_B)
              : contact_wrench_at<false>(plant.surface, ToolOffset{}, x, z_W_in_B);
      f_contact = w.normal_force_N;
      penetration_m = w.penetration_m;
    } else if constexpr (!kPlain) {
      const ContactState c = first.plant_.contact(state_of_lane_0(), Vec3(R.r20, R.r21, R.r22));
      f_contact = c.normal_force_N;
      penetration_m = c.penetration_m;
    }

    if (k == next_control) {
      next_control += first.ticks_.control_every;
      const EulerRates<L> rates = euler_rates_from_row(R.r20, R.r21, R.r22, x[10], x[11], x[12]);
      FlightSignals<L> s;
      s.z_m = x[2];
      s.z_rate_m_s = x[5];
      s.roll_rad = euler.roll_rad;
      s.pitch_rad = euler.pitch_rad;
      s.yaw_rad = euler.yaw_rad;
      s.roll_rate_rad_s = rates.roll_rad_s;
      s.pitch_rate_rad_s = rates.pitch_rad_s;
      s.yaw_rate_rad_s = rates.yaw_rad_s;
      s.cos_roll_cos_pitch = R.r22;
      const ControlStep<L> c = control.update(t, s, f_contact, control_dt, record);
      f_desired = c.f_desired_N;
      yaw_ref = c.yaw_ref_rad;
      const L(&rotor)[4] = c.rotor_command_N;
      const Mask<L> finite = ((rotor[0] - rotor[0]) + (rotor[1] - rotor[1]) +
                              (rotor[2] - rotor[2]) + (rotor[3] - rotor[3])) == broadcast<L>(0.0);
      if (!all(finite)) {
        for (std::size_t i = 0; i < n; ++i) {
          if (metrics[i] && !lane_value(finite, i)) {
            stop(i, SimulationDiverged(t, "the controller produced a non-finite rotor command"));
          }
        }
      }
      for (int j = 0; j < 4; ++j) command[j] = saturated_thrust(plant, rotor[j]);
      // Without lag the command acts at once; with lag the motors start at the first command.
      if constexpr (kLag) {
        if (k == 0) {
          for (std::size_t j = 0; j < 4; ++j) x[13 + j] = command[j];
        }
      } else {
        rotor_wrench(plant, command, held_U);
      }
    }
    const L cos_tilt = episode::cos_tilt_of(&x[6]);
    for (std::size_t i = 0; i < n; ++i) {
      if (!metrics[i]) continue;
      metrics[i]->add({t, lane_value(f_contact, i), lane_value(f_desired, i),
                       lane_value(penetration_m, i), lane_value(cos_tilt, i),
                       lane_value(yaw_ref, i), lane_value(euler.yaw_rad, i), lane_value(x[2], i)});
    }
    if constexpr (!kPlain) {
      if (sink != nullptr && k == next_output && metrics[0]) [[unlikely]] {
        next_output += first.ticks_.output_every;
        sample.t_s = t;
        sample.state = state_of_lane_0();
        sample.euler = {euler.roll_rad, euler.pitch_rad, euler.yaw_rad};
        sample.contact = first.plant_.contact(sample.state, Vec3(R.r20, R.r21, R.r22));
        sample.f_measured_N = sample.contact.normal_force_N;  // ideal force sensor
        sink->on_sample(sample);
      }
    }
    if (k == steps) break;

    // The physics step, then the envelope.
    if (tool_at_cg) [[likely]] {
      x = batch_detail::rk4_lane_step<L, kLag>(plant, x, command, held_U, dt);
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
        if (!metrics[i] || lane_value(inside, i)) continue;
        try {
          sim[i]->throw_diverged(batch_detail::lane_of<L, kLag>(x, i, held_command(i)), t);
        } catch (const SimulationDiverged& d) {
          stop(i, d);
        }
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (metrics[i]) results[i].summary = metrics[i]->finish(steps);
  }
}

template <bool kLag>
QUADFORCE_LANE_CLONES void Simulator::run_lanes(std::span<const Simulator* const> simulations,
                                                std::span<ClosedLoopCommander* const> commanders,
                                                std::span<BatchRunResult> results) {
  std::array<ClosedLoopCommander*, kLaneCount> law_of;
  for (std::size_t lane = 0; lane < kLaneCount; ++lane) {
    law_of[lane] = commanders[lane < commanders.size() ? lane : 0];
  }
  InlineClosedLoop<Lanes4> control(law_of);
  run_loop<Lanes4, kLag, true>(simulations, control, nullptr, results);
}

// Cloned too: AVX's three-operand encoding saves register copies, 17 % of a lone step's
// instructions (callgrind: 1724 to 1437). Without FMA its bits are the baseline copy's.
template <bool kLag, bool kPlain, bool kInlineLaw>
QUADFORCE_LANE_CLONES void Simulator::run_alone(const Simulator& simulation, Commander& commander,
                                                SampleSink* sink, BatchRunResult& result) {
  const Simulator* const simulations[1] = {&simulation};
  const std::span<BatchRunResult> results(&result, 1);
  if constexpr (kInlineLaw) {
    InlineClosedLoop<double> control({static_cast<ClosedLoopCommander*>(&commander)});
    run_loop<double, kLag, kPlain>(simulations, control, sink, results);
  } else {
    VirtualCommander control(commander);
    run_loop<double, kLag, kPlain>(simulations, control, sink, results);
  }
}

template void Simulator::run_lanes<true>(std::span<const Simulator* const>,
                                         std::span<ClosedLoopCommander* const>,
                                         std::span<BatchRunResult>);
template void Simulator::run_lanes<false>(std::span<const Simulator* const>,
                                          std::span<ClosedLoopCommander* const>,
                                          std::span<BatchRunResult>);

void Simulator::run_one(const Simulator& simulation, Commander& commander, SampleSink* sink,
                        BatchRunResult& result) {
  const bool plain = sink == nullptr && simulation.plant_.tool_at_cg();
  const bool inline_law = dynamic_cast<ClosedLoopCommander*>(&commander) != nullptr;
  const auto run = [&]<bool kLag>() {
    if (plain && inline_law) {
      run_alone<kLag, true, true>(simulation, commander, sink, result);
    } else if (plain) {
      run_alone<kLag, true, false>(simulation, commander, sink, result);
    } else if (inline_law) {
      run_alone<kLag, false, true>(simulation, commander, sink, result);
    } else {
      run_alone<kLag, false, false>(simulation, commander, sink, result);
    }
  };
  if (simulation.plant_.has_lag()) {
    run.template operator()<true>();
  } else {
    run.template operator()<false>();
  }
}

}  // namespace quadforce
