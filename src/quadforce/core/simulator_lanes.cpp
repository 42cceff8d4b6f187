// The loop of a closed-loop run without output, written once on the number type L:
// Simulator::run_batch's up to four episodes, one per SIMD lane (L = Lanes4, lanes.hpp), and
// Simulator::run's single episode (L = double). The whole tick runs on L: attitude, contact,
// the closed loop, the thrust limits, RK4 and the envelope. Per lane, in scalars, run only
// what has no lane form: the reference schedules, atan2 and asin, the metrics, and the naming
// of a divergence. So each lane gives exactly the bits of its episode run alone, and of
// Simulator::Episode (runs with output, or with another commander): the same templates, in
// the same order.
#include <array>
#include <optional>

#include "quadforce/core/batch_plant_kernel.hpp"
#include "quadforce/core/episode_parts.hpp"
#include "quadforce/core/simulator.hpp"

namespace quadforce {

template <class L, bool kLag>
[[gnu::always_inline]] inline void Simulator::run_loop(
    std::span<const Simulator* const> simulations, std::span<ClosedLoopCommander* const> commanders,
    std::span<BatchRunResult> results) {
  constexpr std::size_t kLanes = kLanesOf<L>;
  const std::size_t n = simulations.size();
  // Lanes beyond n repeat lane 0: they run, and nothing reads them.
  std::array<const Simulator*, kLanes> sim;
  std::array<ClosedLoopCommander*, kLanes> law_of;
  std::array<const Plant*, kLanes> plants;
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    sim[lane] = simulations[lane < n ? lane : 0];
    law_of[lane] = commanders[lane < n ? lane : 0];
    plants[lane] = &sim[lane]->plant_;
  }
  const Simulator& first = *sim[0];
  const PlantCoefficients<L> plant =
      gather_lanes<PlantCoefficients, L>(plants, [](const Plant& p) -> auto& { return p.coefficients(); });
  const ClosedLoopCoefficients<L> law = gather_lanes<ClosedLoopCoefficients, L>(
      law_of, [](const ClosedLoopCommander& c) -> auto& { return c.coefficients(); });
  const EnvelopeLimits<L> envelope =
      gather_lanes<EnvelopeLimits, L>(sim, [](const Simulator& s) -> auto& { return s.envelope_; });
  const ClosedLoopStructure structure = commanders[0]->structure();
  ClosedLoopMemory<L> memory{};

  // A lane runs while it has metrics.
  std::array<std::optional<episode::MetricsAccumulator>, kLanes> metrics;
  const auto stop = [&](std::size_t i, const SimulationDiverged& d) {
    results[i].diverged = d;
    metrics[i].reset();
  };
  std::array<VehicleState, kLanes> initial;
  L initial_yaw;
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    initial[lane] = sim[lane]->initial_state();
    set_lane(initial_yaw, lane, sim[lane]->scenario_.initial.attitude.yaw_rad);
  }
  for (std::size_t i = 0; i < n; ++i) {
    commanders[i]->references().reset();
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

  const double dt = first.scenario_.time.physics_dt_s;
  const double control_dt = first.scenario_.time.control_dt_s;
  const long long steps = first.ticks_.physics_steps;
  long long next_control = 0;
  double t = first.time_of(0);
  for (long long k = 0;; ++k) {
    // The tick: attitude, contact, control, metrics (Simulator::Episode::tick).
    const RotationEntries<L> R = rotation_entries(x[6], x[7], x[8], x[9]);
    EulerAngles<L> euler = euler_from_entries(R);
    euler.yaw_rad = yaw.update(euler.yaw_rad);
    const L z_W_in_B[3] = {R.r20, R.r21, R.r22};
    const ContactWrench<L> contact =
        ceiling_wrench_at_cg(plant.ceiling, x[2], x[5], z_W_in_B, x[10], x[11], x[12]);
    const L penetration_m = x[2] - plant.ceiling.height_m;

    if (k == next_control) {
      next_control += first.ticks_.control_every;
      const EulerRates<L> rates = euler_rates_from_row(R.r20, R.r21, R.r22, x[10], x[11], x[12]);
      FlightSignals<L> s;
      for (std::size_t lane = 0; lane < kLanes; ++lane) {
        const ReferencesAt& r = law_of[lane]->references().at(t);
        set_lane(s.z_ref_m, lane, r.flight.z_m);
        set_lane(s.roll_ref_rad, lane, r.flight.roll_rad);
        set_lane(s.pitch_ref_rad, lane, r.flight.pitch_rad);
        set_lane(s.yaw_ref_rad, lane, r.flight.yaw_rad);
        set_lane(f_desired, lane, r.force_N);
      }
      s.z_m = x[2];
      s.z_rate_m_s = x[5];
      s.roll_rad = euler.roll_rad;
      s.pitch_rad = euler.pitch_rad;
      s.yaw_rad = euler.yaw_rad;
      s.roll_rate_rad_s = rates.roll_rad_s;
      s.pitch_rate_rad_s = rates.pitch_rad_s;
      s.yaw_rate_rad_s = rates.yaw_rad_s;
      s.cos_roll_cos_pitch = R.r22;
      yaw_ref = s.yaw_ref_rad;
      const ClosedLoopOutput<L> o = closed_loop_law(law, structure, memory, t, s,
                                                    contact.normal_force_N, f_desired, control_dt);
      const L* rotor = o.flight.rotor_forces_N;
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
    bool running = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (!metrics[i]) continue;
      running = true;
      metrics[i]->add({t, lane_value(contact.normal_force_N, i), lane_value(f_desired, i),
                       lane_value(penetration_m, i), lane_value(cos_tilt, i),
                       lane_value(yaw_ref, i), lane_value(euler.yaw_rad, i), lane_value(x[2], i)});
    }
    if (k == steps || !running) break;

    // The physics step, then the envelope (Simulator::Episode::advance).
    x = batch_detail::rk4_lane_step<L, kLag>(plant, x, command, held_U, dt);
    t = first.time_of(k + 1);
    const L* thrust = command;
    if constexpr (kLag) thrust = &x[13];
    const Mask<L> inside = episode::inside_envelope(
        envelope, episode::StateView<L>{&x[0], &x[3], &x[6], &x[10], thrust});
    if (!all(inside)) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!metrics[i] || lane_value(inside, i)) continue;
        const Vec4 held(lane_value(command[0], i), lane_value(command[1], i),
                        lane_value(command[2], i), lane_value(command[3], i));
        try {
          sim[i]->throw_diverged(batch_detail::lane_of<L, kLag>(x, i, held), t);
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
  run_loop<Lanes4, kLag>(simulations, commanders, results);
}

// Cloned too: AVX's three-operand encoding saves register copies, 17 % of a lone step's
// instructions (callgrind: 1724 to 1437). Without FMA its bits are the baseline copy's.
template <bool kLag>
QUADFORCE_LANE_CLONES void Simulator::run_alone(const Simulator& simulation, ClosedLoopCommander& commander,
                          BatchRunResult& result) {
  const Simulator* const simulations[1] = {&simulation};
  ClosedLoopCommander* const commanders[1] = {&commander};
  run_loop<double, kLag>(simulations, commanders, std::span<BatchRunResult>(&result, 1));
}

template void Simulator::run_lanes<true>(std::span<const Simulator* const>,
                                         std::span<ClosedLoopCommander* const>,
                                         std::span<BatchRunResult>);
template void Simulator::run_lanes<false>(std::span<const Simulator* const>,
                                          std::span<ClosedLoopCommander* const>,
                                          std::span<BatchRunResult>);
template void Simulator::run_alone<true>(const Simulator&, ClosedLoopCommander&, BatchRunResult&);
template void Simulator::run_alone<false>(const Simulator&, ClosedLoopCommander&, BatchRunResult&);

}  // namespace quadforce
