// The whole-run driver of the engine's tick (engine/advance.hpp): every lane from its start
// to its duration or divergence, with the run's metrics attached and, with a SampleSink, its
// trajectory. Private, like advance.hpp: engine/run_loops.cpp (any Controller, one episode) and
// engine/compiled_law_of.hpp (a compiled law, alone or in lanes) instantiate it, once per
// instruction set.
#pragma once

#include <array>
#include <optional>
#include <span>

#include "quadforce/engine/advance.hpp"
#include "quadforce/engine/observers.hpp"

namespace quadforce::engine {

/// Runs simulations (at most C::kLanes, all batching with the first) with `control` from their
/// start to their end; results[i] is simulations[i]'s summary, and divergence if it diverged.
template <class C, class Control>
[[gnu::always_inline]] inline void run_episodes(std::span<const Simulator* const> simulations,
                                                Control& control, SampleSink* sink,
                                                std::span<BatchRunResult> results) {
  using L = typename C::L;
  constexpr std::size_t kLanes = C::kLanes;
  typename C::Lanes lanes;
  // At most kLanes (simulate_lanes checks): the bound also spares GCC a false overflow warning.
  lanes.n = std::min(simulations.size(), kLanes);
  // Lanes beyond n repeat lane 0: they run, and nothing reads them.
  std::array<const Plant*, kLanes> plants;
  std::array<std::optional<ReferenceTracker>, kLanes> references;
  std::array<VehicleState, kLanes> initial;
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    const Simulator* sim = simulations[lane < lanes.n ? lane : 0];
    lanes.simulator[lane] = sim;
    plants[lane] = &sim->plant();
    references[lane].emplace(sim->scenario().references);
    lanes.references[lane] = &*references[lane];
    initial[lane] = sim->initial_state();
  }
  const Simulator& first = *lanes.simulator[0];
  EpisodeModel<L> model;
  model.plant = gather_lanes<PlantCoefficients, L>(plants, [](const Plant& p) -> auto& { return p.coefficients(); });
  model.envelope = gather_lanes<EnvelopeLimits, L>(lanes.simulator, [](const Simulator& s) -> auto& { return s.envelope(); });
  model.last_tick = broadcast<L>(double(first.ticks().physics_steps));

  typename C::State s;
  s.x = batch_detail::pack<L, C::kLag>(initial);
  L initial_yaw;
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    set_lane(initial_yaw, lane, lanes.simulator[lane]->scenario().initial.attitude.yaw_rad);
  }
  s.yaw = YawUnwrapper<L>(initial_yaw);
  s.tick = broadcast<L>(0.0);
  s.t_s = time_of(s.tick, first.ticks_per_second(), first.scenario().time.physics_dt_s);

  using Accumulators = std::array<std::optional<episode::MetricsAccumulator>, kLanes>;
  using Metrics = RunMetrics<L, Accumulators, episode::LaneMetrics<L>,
                             C::kBranch == ContactBranch::kCeiling>;
  Metrics metrics;
  for (std::size_t lane = 0; lane < kLanes; ++lane) metrics.restart_lane(lane, lanes.simulator[lane]->scenario());
  // Lane i ends: its metrics, and the divergence that stopped it.
  const auto on_end = [&](std::size_t i, LaneEnd how, const SimulationDiverged* d, long long steps) {
    RunSummary& r = results[i].summary;
    r = metrics.finish(i, steps, how == LaneEnd::kDuration);
    if (how == LaneEnd::kDiverged) {
      results[i].diverged = *d;
      mark_diverged(r, *d);
    }
  };
  for (std::size_t i = 0; i < lanes.n; ++i) {
    lanes.running[i] = true;
    try {
      lanes.simulator[i]->check_envelope(initial[i], 0.0);
    } catch (const SimulationDiverged& d) {
      lanes.running[i] = false;
      on_end(i, LaneEnd::kDiverged, &d, 0);
    }
  }
  s.truth = sense<C>(model, s.x, s.yaw, s.friction, first.plant());
  sample_sensors<C>(s, SensorPlan::of(first.scenario().sensors, first.scenario().time.physics_dt_s));
  if constexpr (C::kPlain) {
    (void)sink;
    advance<C, false>(model, s, lanes, control, metrics, on_end);
  } else {
    Samples samples(sink, first.ticks().output_every,
                    SensorPlan::of(first.scenario().sensors, first.scenario().time.physics_dt_s));
    BothObservers<Metrics, Samples> observers{metrics, samples};
    advance<C, false>(model, s, lanes, control, observers, on_end);
  }
}

/// The loop of a plain run (kPlain) or not, its contact branch fixed where it can be.
template <class Sensors, class L, bool kLag, bool kPlain, bool kCeiling>
using RunLoop = Loop<Sensors, L, kLag,
                     !kPlain ? ContactBranch::kPerCall
                             : (kCeiling ? ContactBranch::kCeiling : ContactBranch::kGeneral)>;

/// Calls run.template operator()<Sensors, kLag, kPlain, kCeiling>() with the loop of one
/// episode of `simulation`: its sensor model, motor lag, plain (no sink, the tool at the centre
/// of gravity) or not, and for a plain loop a ceiling or another surface.
template <class Run>
void with_lone_loop(const Simulator& simulation, SampleSink* sink, Run&& run) {
  const bool plain = sink == nullptr && simulation.plant().tool_at_cg();
  const bool ceiling = simulation.plant().ceiling();
  with_sensor_model(simulation.scenario().sensors.model, [&]<class Sensors>() {
    const auto with_lag = [&]<bool kLag>() {
      if (plain && ceiling) {
        run.template operator()<Sensors, kLag, true, true>();
      } else if (plain) {
        run.template operator()<Sensors, kLag, true, false>();
      } else {
        run.template operator()<Sensors, kLag, false, false>();
      }
    };
    if (simulation.plant().has_lag()) {
      with_lag.template operator()<true>();
    } else {
      with_lag.template operator()<false>();
    }
  });
}

}  // namespace quadforce::engine
