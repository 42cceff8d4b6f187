// The multi-rate loop: command hold between control updates, the sample grid, the closed-loop
// hover equilibrium, and divergence reporting.
#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "quadforce/control/rotor_replay.hpp"
#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/engine/simulator.hpp"

namespace quadforce {
namespace {

Scenario hover_scenario() {
  Scenario s;
  s.name = "hover";
  s.time = TimeSettings{2.0, 0.001, 0.005, 0.01};
  s.initial.position_W_m = Vec3(0, 0, 2.0);
  s.references.z_m = Schedule(2.0);
  s.gains.altitude = PidGains{20.0, 0.0, 8.0};
  s.gains.roll = s.gains.pitch = PidGains{10.0, 0.0, 4.0};
  s.gains.yaw = PidGains{20.0, 0.0, 4.0};
  return s;
}

struct Recorder final : SampleSink {
  std::vector<Sample> samples;
  void on_sample(const Sample& s) override { samples.push_back(s); }
};

TEST(Simulator, SamplesLieOnTheOutputGridIncludingBothEnds) {
  const Scenario s = hover_scenario();
  Recorder rec;
  PaperController c(paper_controller_params(s));
  const RunSummary r = Simulator(s).run(c, &rec);
  EXPECT_EQ(r.physics_steps, 2000);
  ASSERT_EQ(rec.samples.size(), 201u);
  // 1 / physics_dt = 1000 ticks per second: t_k = k / 1000, so 0.01 s prints as 0.01.
  for (std::size_t i = 0; i < rec.samples.size(); ++i) {
    EXPECT_EQ(rec.samples[i].t_s, double(i * 10) / 1000.0);
  }
}

TEST(Simulator, TimesOfAStepThatIsNoWholeFractionOfASecondAreTicksTimesTheStep) {
  Scenario s = hover_scenario();
  s.time = TimeSettings{0.3, 0.003, 0.003, 0.003};  // 333.3... ticks per second
  Recorder rec;
  PaperController c(paper_controller_params(s));
  Simulator(s).run(c, &rec);
  ASSERT_EQ(rec.samples.size(), 101u);
  for (std::size_t i = 0; i < rec.samples.size(); ++i) {
    EXPECT_EQ(rec.samples[i].t_s, double(i) * 0.003);
  }
}

TEST(Simulator, ClosedLoopHoverIsAnEquilibrium) {
  const Scenario s = hover_scenario();
  Recorder rec;
  PaperController c(paper_controller_params(s));
  const RunSummary r = Simulator(s).run(c, &rec);
  EXPECT_NEAR(r.final_z_m, 2.0, 1e-12);
  EXPECT_FALSE(r.contact_time_s.has_value());
  for (const Sample& x : rec.samples) EXPECT_NEAR(x.state.rotor_thrust_N[0], 9.81 / 4.0, 1e-9);
}

TEST(Simulator, CommandsAreHeldBetweenControlUpdates) {
  Scenario s = hover_scenario();
  s.time.output_dt_s = 0.001;
  s.references.z_m = Schedule(2.0, {{0.0, 2.5, 1.0}});  // a ramp: the command changes every update
  Recorder rec;
  PaperController c(paper_controller_params(s));
  Simulator(s).run(c, &rec);
  int changes_off_grid = 0;
  int changes_on_grid = 0;
  for (std::size_t k = 1; k < 1000; ++k) {
    const bool changed = rec.samples[k].state.rotor_thrust_N != rec.samples[k - 1].state.rotor_thrust_N;
    if (changed && k % 5 != 0) ++changes_off_grid;
    if (changed && k % 5 == 0) ++changes_on_grid;
  }
  EXPECT_EQ(changes_off_grid, 0);
  EXPECT_GT(changes_on_grid, 150);
}

TEST(Simulator, ADivergingRunStopsWithTheTimeAndTheCause) {
  Scenario s = hover_scenario();
  s.time.control_dt_s = 0.01;
  s.gains.altitude.kd = 1000.0;  // kd dt = 10 > 2: the discrete velocity loop is unstable
  s.references.z_m = Schedule(2.0, {{0.1, 2.1, 0.0}});
  PaperController c(paper_controller_params(s));
  try {
    Simulator(s).run(c, nullptr);
    FAIL() << "expected SimulationDiverged";
  } catch (const SimulationDiverged& e) {
    EXPECT_GT(e.time_s(), 0.1);
    EXPECT_LT(e.time_s(), 2.0);
    EXPECT_NE(std::string(e.what()).find("t = "), std::string::npos);
    EXPECT_NE(e.cause().find("max_speed"), std::string::npos) << e.cause();
  }
}

TEST(Simulator, ANonFiniteStateStopsTheRunInsteadOfReachingTheOutput) {
  Scenario s = hover_scenario();
  // The controller does not use the inertia: the NaN reaches w_dot, not the command.
  s.plant.vehicle.inertia_kg_m2.x() = std::numeric_limits<double>::quiet_NaN();
  Recorder rec;
  PaperController c(paper_controller_params(s));
  try {
    Simulator(s).run(c, &rec);
    FAIL() << "expected SimulationDiverged";
  } catch (const SimulationDiverged& e) {
    EXPECT_EQ(e.time_s(), 0.001);
    EXPECT_NE(e.cause().find("no longer finite"), std::string::npos) << e.cause();
  }
  for (const Sample& x : rec.samples) EXPECT_TRUE(x.state.p_W_m.allFinite());
}

/// Runs s with commander c twice, without and with a recorder: the samples must not change the
/// run, and the last sample is the state the metrics end on.
void expect_output_leaves_the_run_unchanged(const Scenario& s, Controller& c) {
  const Simulator sim(s);
  const RunSummary quiet = sim.run(c, nullptr);
  Recorder rec;
  const RunSummary recorded = sim.run(c, &rec);
  EXPECT_EQ(quiet.final_z_m, recorded.final_z_m);
  EXPECT_EQ(quiet.peak_force_N, recorded.peak_force_N);
  EXPECT_EQ(quiet.max_penetration_m, recorded.max_penetration_m);
  EXPECT_EQ(quiet.max_tilt_rad, recorded.max_tilt_rad);
  EXPECT_EQ(quiet.yaw_rmse_rad, recorded.yaw_rmse_rad);
  EXPECT_EQ(quiet.contact_time_s, recorded.contact_time_s);
  ASSERT_FALSE(rec.samples.empty());
  EXPECT_EQ(rec.samples.back().t_s, s.time.duration_s);
  EXPECT_EQ(rec.samples.back().state.p_W_m.z(), recorded.final_z_m);
}

TEST(Simulator, OutputLeavesAClosedLoopWithAToolOffsetAndMotorLagUnchanged) {
  Scenario s = hover_scenario();
  // The tool, 10 cm above the centre and 5 cm forward, reaches the ceiling as z_ref rises.
  s.plant.vehicle.tool_offset_B_m = Vec3(0.05, 0.0, 0.1);
  s.plant.vehicle.rotor.time_constant_s = 0.02;
  s.plant.surface.point_W_m = Vec3(0.0, 0.0, 2.105);
  s.references.z_m = Schedule(2.0, {{0.5, 2.02, 0.5}});
  PaperController c(paper_controller_params(s));
  expect_output_leaves_the_run_unchanged(s, c);
  EXPECT_TRUE(Simulator(s).run(c, nullptr).contact_time_s.has_value());
}

TEST(Simulator, OutputLeavesAnOpenLoopReplayUnchangedAndRecordsItsInputs) {
  const Scenario s = hover_scenario();
  // Hover thrust, then the front rotor a little stronger: the vehicle pitches and drifts.
  const Vec4 hover = Vec4::Constant(9.81 / 4.0);
  const Vec4 tilting(9.81 / 4.0 + 0.01, 9.81 / 4.0, 9.81 / 4.0, 9.81 / 4.0);
  RotorReplayController c({{0.0, hover}, {1.0, tilting}});
  expect_output_leaves_the_run_unchanged(s, c);
  Recorder rec;
  Simulator(s).run(c, &rec);
  for (const Sample& x : rec.samples) {
    const Vec4 command(x.control.rotor_thrust_N[0], x.control.rotor_thrust_N[1],
                       x.control.rotor_thrust_N[2], x.control.rotor_thrust_N[3]);
    EXPECT_EQ(command, x.t_s < 1.0 ? hover : tilting) << "t = " << x.t_s;
  }
}

TEST(Simulator, ADivergingRunWithOutputRecordsOnlyTheTicksBeforeTheDivergence) {
  // Two causes: the state leaves the envelope (found after a physics step), and the controller
  // overflows (found in the middle of a tick, before that tick's sample).
  Scenario envelope = hover_scenario();
  envelope.envelope.max_speed_m_s = 0.05;
  envelope.references.z_m = Schedule(2.0, {{0.1, 3.0, 0.0}});  // a 1 m step: too fast a climb
  Scenario overflow = hover_scenario();
  overflow.gains.altitude.kp = 1e308;
  overflow.references.z_m = Schedule(2.0, {{0.1, 12.0, 0.0}});  // kp times 10 m overflows
  for (const Scenario& s : {envelope, overflow}) {
    Recorder rec;
    PaperController c(paper_controller_params(s));
    try {
      Simulator(s).run(c, &rec);
      ADD_FAILURE() << "expected SimulationDiverged";
    } catch (const SimulationDiverged& e) {
      ASSERT_FALSE(rec.samples.empty()) << e.what();
      EXPECT_LT(rec.samples.back().t_s, e.time_s()) << e.what();
      EXPECT_LE(rec.samples.back().state.v_W_m_s.norm(), s.envelope.max_speed_m_s) << e.what();
    }
  }
}

TEST(Simulator, RejectsPeriodsThatAreNotMultiplesOfThePhysicsStep) {
  Scenario s = hover_scenario();
  s.time.control_dt_s = 0.0025;
  EXPECT_THROW(Simulator{s}, std::invalid_argument);
}

}  // namespace
}  // namespace quadforce
