// Google Benchmark suite of the simulation core: the pieces of one physics step, and whole
// paper-force episodes. Built with the project, not part of the tests; numbers and how to
// reproduce them are in docs/performance.md.
#include <benchmark/benchmark.h>

#include "quadforce/control/admittance_filter.hpp"
#include "quadforce/lanes/rk4_kernel.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/trajectory_columns.hpp"
#include "quadforce/io/trajectory_csv.hpp"
#include "quadforce/io/trajectory_npy.hpp"

namespace {

using namespace quadforce;

Scenario paper_force(const std::vector<std::string>& sets = {"duration=30"}) {
  return io::load_scenario(*io::builtin_source("paper-force"), sets);
}

/// A state in contact, pressing and turning: every branch of the derivative is live.
VehicleState pressing_state() {
  VehicleState x;
  x.p_W_m = Vec3(0.01, -0.02, 5.005);
  x.v_W_m_s = Vec3(0.001, 0.0, 0.002);
  x.q_WB = quaternion_from_euler(EulerZYX{0.001, -0.002, 0.5});
  x.w_B_rad_s = Vec3(0.01, 0.02, 0.15);
  return x;
}

void BM_Derivative(benchmark::State& state) {
  const Plant plant(paper_force().plant);
  const VehicleState x = pressing_state();
  const Vec4 F = Vec4::Constant(3.7);
  for (auto _ : state) benchmark::DoNotOptimize(plant.derivative(x, F));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Derivative);

void BM_Rk4Step(benchmark::State& state) {
  const Plant plant(paper_force().plant);
  VehicleState x = pressing_state();
  const Vec4 F = Vec4::Constant(3.7);
  for (auto _ : state) {
    x = plant.rk4_step(x, F, 0.001);
    benchmark::DoNotOptimize(x);
    x.p_W_m.z() = 5.005;  // stay in contact, every iteration the same work
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Rk4Step);

/// The lanes' RK4 step, compiled once per instruction set as in the library.
QUADFORCE_LANE_CLONES void rk4_step_four_lanes(const PlantCoefficients<Lanes4>& c,
                                               std::array<VehicleState, kLaneCount>& x,
                                               const std::array<Vec4, kLaneCount>& F) {
  batch_detail::rk4_step_in_lanes<false>(c, x, F, 0.001);
}

/// Four lanes' RK4 steps at once; items = lane steps, to compare with BM_Rk4Step.
void BM_Rk4StepFourLanes(benchmark::State& state) {
  const Plant plant(paper_force().plant);
  const std::array<const Plant*, kLaneCount> plants{&plant, &plant, &plant, &plant};
  const PlantCoefficients<Lanes4> coefficients = batch_detail::gather(plants);
  std::array<VehicleState, kLaneCount> x;
  x.fill(pressing_state());
  std::array<Vec4, kLaneCount> F;
  F.fill(Vec4::Constant(3.7));
  for (auto _ : state) {
    rk4_step_four_lanes(coefficients, x, F);
    benchmark::DoNotOptimize(x);
    for (VehicleState& lane : x) lane.p_W_m.z() = 5.005;  // stay in contact
  }
  state.SetItemsProcessed(kLaneCount * state.iterations());
}
BENCHMARK(BM_Rk4StepFourLanes);

void BM_ControllerUpdate(benchmark::State& state) {
  const Scenario s = paper_force();
  PaperController commander(paper_controller_params(s));
  ControllerInput in;
  in.t_s = 20.0;
  in.p_W_m[2] = 5.005;
  in.roll_rad = 0.001;
  in.pitch_rad = -0.002;
  in.yaw_rad = 0.5;
  in.f_contact_N = 4.9;
  in.z_ref_m = 5.0;
  in.f_desired_N = 5.0;
  ControllerOutput out;
  for (auto _ : state) {
    commander.update(in, 0.001, out);
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ControllerUpdate);

void BM_AdmittanceFilterStep(benchmark::State& state) {
  AdmittanceFilter filter(AdmittanceParams{1.0, 400.0, 1.0}, 0.001);
  double input = -5.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(filter.step(input));
    input = -input;  // bounded
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AdmittanceFilterStep);

/// A whole paper-force episode (30 s at 1 kHz); items = physics steps. output: 0 = off, 1 = every
/// tick (output.dt = 1 ms) into a TrajectoryCsv, 2 = into a TrajectoryNpy, both kept in memory
/// and sized for the run as `quadforce run` does.
void BM_PaperForceEpisode(benchmark::State& state) {
  const long output = state.range(0);
  const Scenario s = paper_force();
  const Simulator sim(s);
  const CompiledLaw& law = *controller_registry().compiled_law("paper");  // as `quadforce run`
  const std::size_t samples = io::trajectory_samples(sim.ticks());
  long long steps = 0;
  for (auto _ : state) {
    if (output == 1) {
      io::TrajectoryCsv csv(samples);
      steps += law.simulate(sim, &csv).summary.physics_steps;
      benchmark::DoNotOptimize(csv.view().data());
    } else if (output == 2) {
      io::TrajectoryNpy npy(samples);
      steps += law.simulate(sim, &npy).summary.physics_steps;
      benchmark::DoNotOptimize(npy.file().data());
    } else {
      steps += law.simulate(sim, nullptr).summary.physics_steps;
    }
  }
  state.SetItemsProcessed(steps);  // the time column is per episode (ms)
}
BENCHMARK(BM_PaperForceEpisode)
    ->ArgName("output")
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);

/// Four paper-force episodes at once (the paper law's simulate_lanes, as sweeps run them), ceiling
/// stiffness 1000, 1500, 2000 and 2500 N/m; items = physics steps of all four, so that
/// items_per_second compares with BM_PaperForceEpisode/output:0.
void BM_PaperForceBatchOfFour(benchmark::State& state) {
  std::vector<Scenario> scenarios;
  for (int i = 0; i < kLaneCount; ++i) {
    scenarios.push_back(paper_force(
        {"duration=30", "environment.surface.stiffness=" + std::to_string(1000 + 500 * i)}));
  }
  std::vector<Simulator> sims(scenarios.begin(), scenarios.end());
  std::vector<const Simulator*> sim_pointers;
  for (int i = 0; i < kLaneCount; ++i) sim_pointers.push_back(&sims[static_cast<std::size_t>(i)]);
  const CompiledLaw& law = *controller_registry().compiled_law("paper");
  long long steps = 0;
  for (auto _ : state) {
    for (const BatchRunResult& r : law.simulate_lanes(sim_pointers)) {
      steps += r.summary.physics_steps;
    }
  }
  state.SetItemsProcessed(steps);  // the time column is per batch of four episodes (ms)
}
BENCHMARK(BM_PaperForceBatchOfFour)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
