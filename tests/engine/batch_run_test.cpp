// A compiled law's simulate_lanes (the paper kind's) runs four episodes in SIMD lanes. Each
// lane's summary, or its divergence, must be exactly what the episode gives when run alone
// (the same loop on one episode), with the law inline and through the PaperController's
// virtual update: both without output and with a trajectory sink, whose samples must not
// disturb the run.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "support/summaries.hpp"

namespace quadforce {
namespace {

/// A built-in, 30 s long, with `sets` applied after the duration.
Scenario builtin(const std::string& name, const std::vector<std::string>& sets) {
  std::vector<std::string> all{"duration=30"};
  all.insert(all.end(), sets.begin(), sets.end());
  return io::load_scenario(*io::builtin_source(name), all);
}

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }
using test::expect_identical;

/// Takes every sample and keeps none: a run with output, without the cost of keeping it.
class DiscardingSink final : public SampleSink {
 public:
  void on_sample(const Sample&) override { ++samples; }
  long long samples = 0;
};

/// One run alone, through simulate (no throw): its summary up to a divergence, and the
/// divergence; run() must throw that same divergence.
/// The paper kind's compiled law (engine/compiled_law.hpp), as the registry holds it.
const CompiledLaw& paper_law() { return *controller_registry().compiled_law("paper"); }

/// One run alone with the law inline, which must equal the run of a PaperController through its
/// virtual update bit for bit (summary and divergence) and, through simulate (no throw), its
/// summary up to a divergence; run() must throw that same divergence.
BatchRunResult run_alone(const Scenario& scenario, SampleSink* sink) {
  PaperController commander(paper_controller_params(scenario));
  const Simulator simulator(scenario);
  const BatchRunResult r = paper_law().simulate(simulator, sink);
  const BatchRunResult virtual_run = simulator.simulate(commander, sink);
  expect_identical(virtual_run.summary, r.summary, "the virtual update against the inline law");
  EXPECT_EQ(virtual_run.diverged.has_value(), r.diverged.has_value());
  if (r.diverged) {
    EXPECT_EQ(std::string(virtual_run.diverged->what()), std::string(r.diverged->what()));
    EXPECT_THROW(simulator.run(commander, nullptr), SimulationDiverged);
  }
  return r;
}

/// Runs the scenarios alone (without and with output) and as one batch, compares every
/// outcome, returns the batch's.
std::vector<BatchRunResult> expect_batch_equals_single_runs(const std::vector<Scenario>& scenarios) {
  std::vector<Simulator> sims(scenarios.begin(), scenarios.end());
  std::vector<const Simulator*> sim_pointers;
  for (std::size_t i = 0; i < sims.size(); ++i) sim_pointers.push_back(&sims[i]);
  const std::vector<BatchRunResult> batch = paper_law().simulate_lanes(sim_pointers);
  EXPECT_EQ(batch.size(), scenarios.size());
  for (std::size_t i = 0; i < std::min(batch.size(), scenarios.size()); ++i) {
    DiscardingSink sink;
    for (SampleSink* output : {static_cast<SampleSink*>(nullptr), static_cast<SampleSink*>(&sink)}) {
      const std::string what =
          "lane " + std::to_string(i) + (output != nullptr ? ", alone with output" : ", alone");
      const BatchRunResult alone = run_alone(scenarios[i], output);
      if (!alone.diverged && output != nullptr) {
        EXPECT_GT(sink.samples, 0) << what << ": recorded nothing";
      }
      // The metrics agree whether or not the run diverged (a diverged run's up to then).
      expect_identical(batch[i].summary, alone.summary, what);
      if (!alone.diverged) {
        EXPECT_FALSE(batch[i].diverged) << what << ": " << batch[i].diverged->what();
      } else if (!batch[i].diverged) {
        ADD_FAILURE() << what << " should have diverged: " << alone.diverged->what();
      } else {
        EXPECT_EQ(std::string(batch[i].diverged->what()), std::string(alone.diverged->what()))
            << what;
        EXPECT_EQ(bits(batch[i].diverged->time_s()), bits(alone.diverged->time_s())) << what;
      }
    }
  }
  return batch;
}

TEST(BatchRun, FourPaperForceVariantsGiveTheSummariesOfFourSingleRuns) {
  expect_batch_equals_single_runs({
      builtin("paper-force", {}),
      builtin("paper-force", {"environment.surface.stiffness=3000"}),
      builtin("paper-force-damped", {"environment.surface.yaw_friction_coefficient=0.02"}),
      builtin("paper-force", {"vehicle.mass=1.2", "environment.surface.distance=5.01"}),
  });
}

TEST(BatchRun, ALaneThatDivergesStopsAloneWithTheSameMessage) {
  // Lane 1 breaks the speed envelope during the climb, lane 3 the distance envelope when it
  // presses into the ceiling; lanes 0 and 2 must run on unaffected.
  const std::vector<Scenario> scenarios{
      builtin("paper-force", {}),
      builtin("paper-force", {"envelope.max_speed=0.05"}),
      builtin("paper-force", {"environment.surface.stiffness=500"}),
      builtin("paper-force", {"envelope.max_distance=5.003"}),
  };
  const std::vector<BatchRunResult> batch = expect_batch_equals_single_runs(scenarios);
  ASSERT_EQ(batch.size(), 4u);
  EXPECT_FALSE(batch[0].diverged);
  ASSERT_TRUE(batch[1].diverged);
  EXPECT_NE(std::string(batch[1].diverged->what()).find("speed"), std::string::npos);
  EXPECT_FALSE(batch[2].diverged);
  ASSERT_TRUE(batch[3].diverged);
  EXPECT_NE(std::string(batch[3].diverged->what()).find("distance"), std::string::npos);
  EXPECT_GT(batch[3].diverged->time_s(), batch[1].diverged->time_s());
  // The diverged lanes keep their metrics up to the divergence: lane 3 pressed the ceiling
  // (5 m, the distance bound 5.003 m) before it left the envelope.
  for (std::size_t i : {1u, 3u}) {
    const RunSummary& r = batch[i].summary;
    EXPECT_EQ(r.status, EpisodeStatus::kDiverged);
    ASSERT_TRUE(r.diverged_time_s.has_value());
    EXPECT_EQ(*r.diverged_time_s, batch[i].diverged->time_s());
    EXPECT_EQ(r.diverged_cause, batch[i].diverged->cause());
    // One RK4 step per tick observed before it: t = steps * physics_dt (1 ms).
    EXPECT_NEAR(double(r.physics_steps) * 1e-3, *r.diverged_time_s, 1e-9);
  }
  ASSERT_TRUE(batch[3].summary.contact_time_s.has_value());
  EXPECT_LT(*batch[3].summary.contact_time_s, *batch[3].summary.diverged_time_s);
  EXPECT_GT(batch[3].summary.peak_force_N, 0.0);
  EXPECT_FALSE(batch[1].summary.contact_time_s.has_value());
}

TEST(BatchRun, MotorLagAndAPartBatch) {
  expect_batch_equals_single_runs({
      builtin("paper-force", {"vehicle.rotor.time_constant=0.02"}),
      builtin("paper-force", {"vehicle.rotor.time_constant=0.05", "vehicle.rotor.thrust_max=6"}),
  });
}

TEST(BatchRun, LanesDifferInGainsFiltersReferencesAndEnvelopes) {
  // The controllers run in lanes too: every number of the closed loop, the schedules and the
  // envelope may differ from lane to lane.
  expect_batch_equals_single_runs({
      builtin("paper-force", {"controller.altitude.kp=25", "controller.yaw.kd=6"}),
      builtin("paper-force", {"force_control.filter.b=300", "force_control.filter.k=2",
                              "references.force=7"}),
      builtin("paper-force", {"force_control.correction_limits.max=0.004",
                              "controller.altitude.integral_limit=0.05"}),
      builtin("paper-force", {"references.yaw.changes=[{time: 12, value: -2.5, ramp: 6}]",
                              "envelope.max_tilt=0.5", "initial.attitude=[0.01, -0.02, 3.1]"}),
  });
}

TEST(BatchRun, ThePositionLoopInLanes) {
  // The paper's task under position control: lanes that move sideways while pressing, with
  // different gains, tilt limits (one clips) and headings.
  const std::vector<std::string> on{"controller.horizontal=position"};
  const auto with = [&](std::vector<std::string> sets) {
    sets.insert(sets.begin(), on.begin(), on.end());
    return builtin("paper-force", sets);
  };
  expect_batch_equals_single_runs({
      with({}),
      with({"references.x={initial: 0, changes: [{time: 5, value: 0.3}]}",
            "controller.position={kp: 6, ki: 0.5, kd: 3, integral_limit: 0.2}"}),
      with({"references.y={initial: 0.1, changes: [{time: 3, value: -2, ramp: 4}]}",
            "controller.max_tilt=0.05"}),
      with({"references.x=0.2", "references.y=-0.1", "initial.attitude=[0, 0, 2.0]"}),
  });
}

TEST(BatchRun, EveryForceLoopModeAndEngagementInLanes) {
  // Per mode and engagement rule, lanes with different numbers: the engagement latches per lane
  // (here at different thresholds and times).
  const std::vector<std::vector<std::string>> structures{
      {"force_control.mode=force", "force_control.filter={a: 1, b: 400, k: 1000}"},
      {"force_control.mode=impedance_reference", "force_control.filter={a: 1, b: 400, k: 1000}",
       "force_control.engage.mode=always"},
      {"force_control.correction_sign=literal_epsilon", "duration=12"},
      {"force_control.engage.mode=at_time", "controller.derivative=measurement"},
      {"force_control.mode=none"},
  };
  for (const std::vector<std::string>& structure : structures) {
    std::vector<Scenario> lanes;
    for (const char* per_lane : {"force_control.engage.threshold=0", "force_control.engage.threshold=2",
                                 "force_control.engage.time=9.5", "force_control.engage.time=11"}) {
      std::vector<std::string> sets = structure;
      sets.push_back(per_lane);
      lanes.push_back(builtin("paper-force", sets));
    }
    SCOPED_TRACE(structure.front());
    expect_batch_equals_single_runs(lanes);
  }
}

TEST(BatchRun, TheHybridModeInLanesEngagingAtDifferentTimes) {
  // Lanes that touch at different times (heights), one that never does, with different
  // stiffnesses (the estimator) and ramps: the approach, the estimator and the feed-forward
  // select per lane.
  expect_batch_equals_single_runs({
      builtin("force-robust", {}),
      builtin("force-robust", {"environment.surface.stiffness=100000", "environment.surface.distance=4.96"}),
      builtin("force-robust", {"environment.surface.distance=6", "references.force=3"}),
      builtin("force-robust", {"environment.surface.stiffness=150", "force_control.hybrid.force_ramp=0",
                               "force_control.hybrid.stiffness=fixed"}),
  });
}

TEST(BatchRun, AControllerThatOverflowsStopsItsLaneWithTheControllersMessage) {
  const std::vector<BatchRunResult> batch = expect_batch_equals_single_runs({
      builtin("paper-force", {}),
      builtin("paper-force", {"controller.altitude.kp=1e308"}),
  });
  ASSERT_EQ(batch.size(), 2u);
  EXPECT_FALSE(batch[0].diverged);
  ASSERT_TRUE(batch[1].diverged);
  EXPECT_NE(std::string(batch[1].diverged->what()).find("non-finite rotor command"),
            std::string::npos);
}

TEST(BatchRun, RefusesEpisodesThatCannotShareTheirSteps) {
  const Scenario base = builtin("paper-force", {});
  const Simulator a(base);
  EXPECT_TRUE(a.batches_with(Simulator(builtin("paper-force", {"environment.surface.stiffness=9"}))));
  EXPECT_FALSE(a.batches_with(Simulator(builtin("paper-force", {"duration=31"}))));
  EXPECT_FALSE(a.batches_with(Simulator(builtin("paper-force", {"vehicle.rotor.time_constant=0.02"}))));
  EXPECT_FALSE(a.batches_with(Simulator(builtin("paper-force", {"vehicle.tool_offset=[0, 0, 0.1]"}))));
  EXPECT_FALSE(a.batches_with(Simulator(builtin("paper-force", {"control_dt=0.002"}))));
  // A different branch of the law: derivative source, force-loop structure (the kind's law
  // decides, CompiledLaw::same_branches; the registry asks both).
  const ControllerRegistry& registry = controller_registry();
  EXPECT_TRUE(registry.share_lanes(a, Simulator(builtin("paper-force", {"force_control.filter.k=9"}))));
  EXPECT_FALSE(registry.share_lanes(a, Simulator(builtin("paper-force", {"controller.derivative=measurement"}))));
  EXPECT_FALSE(registry.share_lanes(a, Simulator(builtin("paper-force", {"force_control.mode=force"}))));
  EXPECT_FALSE(registry.share_lanes(a, Simulator(builtin("paper-force", {"force_control.engage.mode=always"}))));
  EXPECT_FALSE(registry.share_lanes(
      a, Simulator(builtin("paper-force", {"force_control.correction_sign=literal_epsilon"}))));

  const Simulator b(builtin("paper-force", {"duration=31"}));
  const std::vector<const Simulator*> sims{&a, &b};
  EXPECT_THROW((void)paper_law().simulate_lanes(sims), std::invalid_argument);
  // The laws must share their branches too.
  const Simulator other(builtin("paper-force", {"force_control.mode=force"}));
  const std::vector<const Simulator*> mixed{&a, &other};
  EXPECT_THROW((void)paper_law().simulate_lanes(mixed), std::invalid_argument);
}

}  // namespace
}  // namespace quadforce
