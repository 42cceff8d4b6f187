// Simulator::run_batch's loop: up to four episodes, one per SIMD lane (lanes.hpp), their whole
// tick in lanes: attitude, contact, the closed loop, the thrust limits, RK4 and the envelope.
// Per lane, in scalars, run only what has no lane form: the reference schedules, atan2 and
// asin, the metrics, and the naming of a divergence. Each lane gives exactly the bits of
// Simulator::run: the same templates (T = Lanes4 here, double there), in the same order.
#include <array>
#include <optional>

#include "quadforce/core/batch_plant_kernel.hpp"
#include "quadforce/core/episode_parts.hpp"
#include "quadforce/core/simulator.hpp"

namespace quadforce {

using batch_detail::kLanes;

template <bool kLag>
QUADFORCE_LANE_CLONES void Simulator::run_lanes(std::span<const Simulator* const> simulations,
                                                std::span<ClosedLoopCommander* const> commanders,
                                                std::vector<BatchRunResult>& results) {
  using L = Lanes4;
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
      gather_lanes<PlantCoefficients>(plants, [](const Plant& p) -> auto& { return p.coefficients(); });
  const ClosedLoopCoefficients<L> law = gather_lanes<ClosedLoopCoefficients>(
      law_of, [](const ClosedLoopCommander& c) -> auto& { return c.coefficients(); });
  const EnvelopeLimits<L> envelope =
      gather_lanes<EnvelopeLimits>(sim, [](const Simulator& s) -> auto& { return s.envelope_; });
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
    initial_yaw[lane] = sim[lane]->scenario_.initial.attitude.yaw_rad;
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

  batch_detail::LaneState<kLag> x = batch_detail::pack<kLag>(initial);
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
        s.z_ref_m[lane] = r.flight.z_m;
        s.roll_ref_rad[lane] = r.flight.roll_rad;
        s.pitch_ref_rad[lane] = r.flight.pitch_rad;
        s.yaw_ref_rad[lane] = r.flight.yaw_rad;
        f_desired[lane] = r.force_N;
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
                              (rotor[2] - rotor[2]) + (rotor[3] - rotor[3])) == L{};
      if (!all(finite)) {
        for (std::size_t i = 0; i < n; ++i) {
          if (metrics[i] && !finite[i]) {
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
      metrics[i]->add({t, contact.normal_force_N[i], f_desired[i], penetration_m[i], cos_tilt[i],
                       yaw_ref[i], euler.yaw_rad[i], x[2][i]});
    }
    if (k == steps || !running) break;

    // The physics step, then the envelope (Simulator::Episode::advance).
    x = batch_detail::rk4_lane_step<kLag>(plant, x, command, held_U, dt);
    t = first.time_of(k + 1);
    const L* thrust = command;
    if constexpr (kLag) thrust = &x[13];
    const Mask<L> inside = episode::inside_envelope(
        envelope, episode::StateView<L>{&x[0], &x[3], &x[6], &x[10], thrust});
    if (!all(inside)) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!metrics[i] || inside[i]) continue;
        const Vec4 held(command[0][i], command[1][i], command[2][i], command[3][i]);
        try {
          sim[i]->throw_diverged(batch_detail::lane_of<kLag>(x, i, held), t);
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

template void Simulator::run_lanes<true>(std::span<const Simulator* const>,
                                         std::span<ClosedLoopCommander* const>,
                                         std::vector<BatchRunResult>&);
template void Simulator::run_lanes<false>(std::span<const Simulator* const>,
                                          std::span<ClosedLoopCommander* const>,
                                          std::vector<BatchRunResult>&);

}  // namespace quadforce
