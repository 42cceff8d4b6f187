// EpisodeBatch: episodes stepped one control period at a time in SIMD lanes give, lane by lane,
// the bits of the Simulator's run of the same scenario with the same commands; they end at
// their duration or at a divergence as the Simulator's run does, restart one by one, and
// refuse scenarios that cannot share lanes.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "quadforce/control/rotor_replay.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/trajectory_columns.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/engine/episode_batch.hpp"
#include "quadforce/engine/simulator.hpp"
#include "support/summaries.hpp"

namespace quadforce {
namespace {

Scenario builtin(const std::string& name, std::vector<std::string> sets = {}) {
  sets.push_back("output.dt=0.001");  // a sample at every tick (physics_dt)
  return io::load_scenario(*io::builtin_source(name), sets);
}

struct Recorder final : SampleSink {
  std::vector<Sample> samples;
  BatchRunResult result;  ///< the run's
  void on_sample(const Sample& s) override { samples.push_back(s); }
};

/// The Simulator's run of s with its own controller (or `controller`): a sample at every tick.
BatchRunResult reference_run(const Scenario& s, Recorder& rec, Controller* controller = nullptr) {
  std::unique_ptr<Controller> own;
  if (controller == nullptr) {
    own = controller_registry().make(s);
    controller = own.get();
  }
  rec.result = Simulator(s).simulate(*controller, &rec);
  return rec.result;
}

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

/// The paper kind's compiled law: what drives force set-points.
const CompiledLaw* paper_law() { return controller_registry().compiled_law("paper"); }

/// The state and contact of signals equal sample k's, bit for bit, of samples (a sample at
/// every tick); k = e.tick. The rotors' thrust: sample k shows the command of the update at k
/// (made after sensing), the signals the thrust before it: with lag the state's (the same but
/// at tick 0, where the motors start at the first command), without lag the previous command.
void expect_state_bits(const EpisodeSignals& e, const std::vector<Sample>& samples, bool lag,
                       const std::string& where) {
  ASSERT_LT(std::size_t(e.tick), samples.size());
  const Sample& s = samples[std::size_t(e.tick)];
  SCOPED_TRACE(where + " t = " + std::to_string(s.t_s));
  const ControllerInput& m = e.measured;
  ASSERT_EQ(bits(m.t_s), bits(s.t_s));
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(bits(m.p_W_m[k]), bits(s.state.p_W_m[k]));
    ASSERT_EQ(bits(m.v_W_m_s[k]), bits(s.state.v_W_m_s[k]));
    ASSERT_EQ(bits(m.w_B_rad_s[k]), bits(s.state.w_B_rad_s[k]));
  }
  const double q[4] = {s.state.q_WB.x(), s.state.q_WB.y(), s.state.q_WB.z(), s.state.q_WB.w()};
  for (int k = 0; k < 4; ++k) {
    ASSERT_EQ(bits(m.q_WB[k]), bits(q[k]));
    if (e.tick == 0) {
      ASSERT_EQ(e.rotor_thrust_N[k], 0.0);
    } else {
      const Sample& held = lag ? s : samples[std::size_t(e.tick - 1)];
      ASSERT_EQ(bits(e.rotor_thrust_N[k]), bits(held.state.rotor_thrust_N[k]));
    }
  }
  ASSERT_EQ(bits(m.roll_rad), bits(s.euler.roll_rad));
  ASSERT_EQ(bits(m.pitch_rad), bits(s.euler.pitch_rad));
  ASSERT_EQ(bits(m.yaw_rad), bits(s.euler.yaw_rad));
  ASSERT_EQ(bits(m.f_contact_N), bits(s.contact.normal_force_N));
  ASSERT_EQ(bits(e.penetration_m), bits(s.contact.penetration_m));
}

/// Steps `batch` with each episode's scheduled f_d as its force setpoint and checks every
/// episode against its run, sample by sample, to the end; episode i's samples are runs[i].
void step_force_setpoints_to_the_end(EpisodeBatch& batch, const std::vector<Recorder>& runs) {
  std::vector<double> actions(batch.size());
  for (;;) {
    bool running = false;
    for (std::size_t i = 0; i < batch.size(); ++i) {
      const EpisodeSignals& e = batch.signals(i);
      const std::vector<Sample>& samples = runs[i].samples;
      expect_state_bits(e, samples, false, "episode " + std::to_string(i));
      if (e.tick > 0) {  // the controller's signals of the update that began this period
        const ControllerOutput& c = samples[std::size_t(e.tick - 1)].control;
        ASSERT_EQ(bits(e.z_c_m), bits(c.z_c_m));
        ASSERT_EQ(bits(e.z_cmd_m), bits(c.z_cmd_m));
        ASSERT_EQ(e.force_control_engaged, c.force_control_engaged);
      }
      actions[i] = e.measured.f_desired_N;
      running = running || e.end == EpisodeEnd::kRunning;
    }
    if (!running) break;
    batch.step(actions);
  }
  for (std::size_t i = 0; i < batch.size(); ++i) {
    EXPECT_EQ(batch.signals(i).end, EpisodeEnd::kDuration);
    EXPECT_EQ(std::size_t(batch.signals(i).tick) + 1, runs[i].samples.size());
    // The metrics taken in the lanes, step by step, are the run's.
    test::expect_identical(batch.summary(i), runs[i].result.summary,
                           "summary of episode " + std::to_string(i));
  }
}

TEST(EpisodeBatch, ForceSetpointsOfTheScheduleGiveEachEpisodesRunBitForBit) {
  // Five episodes (two groups, three idle lanes), with different parameters and durations.
  const std::vector<Scenario> scenarios = {
      builtin("paper-force", {"duration=14"}),
      builtin("paper-force", {"duration=13", "vehicle.mass=1.1"}),
      builtin("paper-force", {"duration=14", "environment.surface.stiffness=5000"}),
      builtin("paper-force", {"duration=12", "environment.surface.distance=4.97"}),
      builtin("paper-force", {"duration=14", "vehicle.inertia=[0.02,0.02,0.04]"})};
  std::vector<Recorder> runs(scenarios.size());
  for (std::size_t i = 0; i < scenarios.size(); ++i) reference_run(scenarios[i], runs[i]);
  EpisodeBatch batch(scenarios, BatchAction::kForceSetpoint, paper_law());
  step_force_setpoints_to_the_end(batch, runs);
}

/// A recorded episode's samples are its run's, bit for bit, but for the columns of the command
/// at the last tick (a control tick): no command is asked for there, so they hold the one
/// before (the previous sample's, a sample being taken at every tick).
void expect_recorded(const std::vector<Sample>& recorded, const std::vector<Sample>& run) {
  ASSERT_EQ(recorded.size(), run.size());
  ASSERT_GE(run.size(), 2u);
  const std::vector<std::string> held = {"F_F", "F_B", "F_R", "F_L", "z_c", "z_cmd",
                                         "u_T", "u_phi", "u_theta", "u_psi",
                                         "force_control_engaged"};
  for (std::size_t k = 0; k < run.size(); ++k) {
    const io::TrajectoryRow got = io::trajectory_row(recorded[k]);
    const io::TrajectoryRow want = io::trajectory_row(run[k]);
    const io::TrajectoryRow before = io::trajectory_row(k > 0 ? recorded[k - 1] : recorded[k]);
    for (std::size_t c = 0; c < io::kTrajectoryColumnCount; ++c) {
      const std::string name(io::kTrajectoryColumns[c].name);
      const bool last_command =
          k + 1 == run.size() && std::find(held.begin(), held.end(), name) != held.end();
      ASSERT_EQ(bits(got[c]), bits(last_command ? before[c] : want[c]))
          << "sample " << k << " (t = " << run[k].t_s << " s), column " << name;
    }
  }
}

TEST(EpisodeBatch, ARecordedEpisodeInALaneGivesItsRunsSamples) {
  // Episode 2 (lane 2 of the first group) recorded; the force set-points the schedule's, so
  // that the law's signals are the run's too.
  const std::vector<Scenario> scenarios = {
      builtin("paper-force", {"duration=11"}),
      builtin("paper-force", {"duration=11", "vehicle.mass=1.1"}),
      builtin("paper-force", {"duration=11", "environment.surface.stiffness=5000"}),
      builtin("paper-force", {"duration=10"}),
      builtin("paper-force", {"duration=11", "vehicle.inertia=[0.02,0.02,0.04]"})};
  std::vector<Recorder> runs(scenarios.size());
  for (std::size_t i = 0; i < scenarios.size(); ++i) reference_run(scenarios[i], runs[i]);
  EpisodeBatch batch(scenarios, BatchAction::kForceSetpoint, paper_law());
  Recorder recorded;
  batch.record(2, &recorded);
  EXPECT_TRUE(recorded.samples.empty()) << "a recording starts at the episode's next reset";
  batch.reset(2);
  step_force_setpoints_to_the_end(batch, runs);
  expect_recorded(recorded.samples, runs[2].samples);
  // Its restart with no recording writes nothing more.
  batch.record(2, nullptr);
  batch.reset(2);
  const std::size_t count = recorded.samples.size();
  std::vector<double> actions(batch.size(), 5.0);
  batch.step(actions);
  EXPECT_EQ(recorded.samples.size(), count);
}

TEST(EpisodeBatch, ARecordedRotorThrustEpisodeGivesTheReplaysSamples) {
  // Three episodes, the second recorded, each given the replay's commands.
  const Scenario s = builtin("paper-force", {"duration=2"});
  const std::vector<RotorInputRow> rows = {{0.0, Vec4(2.5, 2.5, 2.5, 2.5)},
                                           {0.5, Vec4(2.6, 2.4, 2.5, 2.5)}};
  RotorReplayController replay(rows);
  Recorder run;
  reference_run(s, run, &replay);
  const std::vector<Scenario> scenarios(3, s);
  EpisodeBatch batch(scenarios, BatchAction::kRotorThrusts);
  Recorder recorded;
  batch.record(1, &recorded);
  batch.reset(1);
  while (batch.signals(1).end == EpisodeEnd::kRunning) {
    const Vec4& F = rows[batch.signals(1).measured.t_s >= rows[1].t_s ? 1 : 0].rotor_forces_N;
    std::vector<double> actions;
    for (std::size_t i = 0; i < batch.size(); ++i) actions.insert(actions.end(), F.data(), F.data() + 4);
    batch.step(actions);
  }
  expect_recorded(recorded.samples, run.samples);
}

TEST(EpisodeBatch, TheHybridModeAndAYawTurnStepInLanesBitForBit) {
  const std::vector<Scenario> scenarios = {
      builtin("force-robust", {"duration=31"}),
      builtin("force-robust", {"duration=31", "environment.surface.distance=5.04",
                               "environment.surface.stiffness=100000"})};
  std::vector<Recorder> runs(scenarios.size());
  for (std::size_t i = 0; i < scenarios.size(); ++i) reference_run(scenarios[i], runs[i]);
  EpisodeBatch batch(scenarios, BatchAction::kForceSetpoint, paper_law());
  step_force_setpoints_to_the_end(batch, runs);
}

TEST(EpisodeBatch, RotorThrustsReplayTheRunsCommandsThroughLagLimitsAndALongControlPeriod) {
  // Motor lag, thrust limits that clip, five physics ticks per control period.
  const Scenario s = builtin("paper-force", {"duration=12", "control_dt=0.005",
                                             "vehicle.rotor.time_constant=0.02",
                                             "vehicle.rotor.thrust_max=4.5",
                                             "vehicle.rotor.thrust_min=0"});
  Recorder run;
  reference_run(s, run);
  const Scenario scenarios[] = {s};
  EpisodeBatch batch(scenarios, BatchAction::kRotorThrusts);
  ASSERT_EQ(batch.control_every(), 5);
  bool clipped = false;
  while (batch.signals(0).end == EpisodeEnd::kRunning) {
    const EpisodeSignals& e = batch.signals(0);
    expect_state_bits(e, run.samples, true, "replay");
    const double* F = run.samples[std::size_t(e.tick)].control.rotor_thrust_N;
    batch.step(std::vector<double>(F, F + 4));
    clipped = clipped || batch.signals(0).saturated;
  }
  EXPECT_TRUE(clipped) << "the limits never clipped: the test does not exercise them";
  EXPECT_EQ(batch.signals(0).end, EpisodeEnd::kDuration);
  EXPECT_EQ(std::size_t(batch.signals(0).tick) + 1, run.samples.size());
  expect_state_bits(batch.signals(0), run.samples, true, "last");
  // The same commands, the same metrics: the replay's summary is the run's, bit for bit.
  test::expect_identical(batch.summary(0), run.result.summary, "replayed summary");
}

TEST(EpisodeBatch, ABatchOfOneRunsAToolAwayFromTheCentreOfGravityAsTheSimulatorDoes) {
  // The tool 10 cm above and 5 cm ahead of the centre of gravity: contact comes earlier, and
  // pressing off-centre pitches the vehicle. The one-episode engine, the Simulator's own steps.
  const std::vector<Scenario> scenarios = {
      builtin("paper-force", {"duration=13", "vehicle.tool_offset=[0.05,0,0.1]"})};
  std::vector<Recorder> runs(1);
  reference_run(scenarios[0], runs[0]);
  ASSERT_GT(runs[0].samples.back().contact.normal_force_N, 0.0);
  EpisodeBatch batch(scenarios, BatchAction::kForceSetpoint, paper_law());
  step_force_setpoints_to_the_end(batch, runs);
  const Scenario two[] = {scenarios[0], scenarios[0]};
  EXPECT_THROW(EpisodeBatch(two, BatchAction::kForceSetpoint, paper_law()), std::invalid_argument);
}

TEST(EpisodeBatch, AnEpisodeRestartedMidwayRunsFromItsStartWhileTheOthersGoOn) {
  const Scenario s = builtin("paper-force", {"duration=13"});
  Recorder run;
  reference_run(s, run);
  const std::vector<Scenario> scenarios(3, s);
  EpisodeBatch batch(scenarios, BatchAction::kForceSetpoint, paper_law());
  std::vector<double> actions(3);
  const long long restart_at = 10500;  // in contact: filter, PID and engagement all in use
  for (long long k = 0; k < 12000; ++k) {
    if (k == restart_at) batch.reset(1);
    for (std::size_t i = 0; i < 3; ++i) {
      const EpisodeSignals& e = batch.signals(i);
      const long long expected_tick = i == 1 && k >= restart_at ? k - restart_at : k;
      ASSERT_EQ(e.tick, expected_tick);
      expect_state_bits(e, run.samples, false, "episode " + std::to_string(i));
      actions[i] = e.measured.f_desired_N;
    }
    batch.step(actions);
  }
}

TEST(EpisodeBatch, AHeldEpisodeStaysAtItsTickWhileItsLaneNeighboursAdvance) {
  const Scenario s = builtin("paper-force", {"duration=12"});
  Recorder run;
  reference_run(s, run);
  const std::vector<Scenario> scenarios(3, s);
  EpisodeBatch batch(scenarios, BatchAction::kForceSetpoint, paper_law());
  std::vector<double> f_d(3, 5.0);
  for (int k = 0; k < 10200; ++k) batch.step(f_d);  // in contact
  batch.reset(1);
  const EpisodeSignals start = batch.signals(1);
  const std::vector<std::uint8_t> hold = {0, 1, 0};
  for (int k = 0; k < 7; ++k) batch.step(f_d, hold);  // a vector env's reset steps
  EXPECT_EQ(std::memcmp(&batch.signals(1), &start, sizeof(start)), 0) << "the held lane moved";
  EXPECT_EQ(batch.signals(0).tick, 10207);
  for (int k = 0; k < 3000; ++k) {
    for (std::size_t i = 0; i < 3; ++i) {
      expect_state_bits(batch.signals(i), run.samples, false, "episode " + std::to_string(i));
    }
    batch.step(f_d);
  }
}

/// observe() takes the rows and rewards of episodes the last step left in the lanes straight
/// from them: they are those of their signals, bit for bit, with ideal sensors and with a
/// sensor whose measurement is not the truth (the reward reads the truth, the row the
/// measurement), through contact, a held lane and a restart.
TEST(EpisodeBatch, ObservedRowsAndRewardsAreThoseOfTheEpisodesSignals) {
  for (const std::vector<std::string>& sensors :
       {std::vector<std::string>{},
        std::vector<std::string>{"sensors.model=sampled_force", "sensors.force_sample_period=0.005",
                                 "sensors.force_delay=0.003"}}) {
    std::vector<Scenario> scenarios;
    for (const char* mass : {"1", "1.05", "1.1", "0.95", "1.2", "0.9"}) {
      std::vector<std::string> sets = sensors;
      sets.push_back(std::string("vehicle.mass=") + mass);
      scenarios.push_back(builtin("paper-force", sets));
    }
    const std::size_t n = scenarios.size();
    SCOPED_TRACE(sensors.empty() ? "ideal sensors" : "sampled force");
    EpisodeBatch batch(scenarios, BatchAction::kForceSetpoint, paper_law());
    std::vector<double> f_d(n, 5.0), lanes(n * kObservationSize), from_signals(lanes.size()),
        lane_rewards(n), again(lanes.size()), again_rewards(n);
    std::vector<std::uint8_t> hold(n, 0);
    bool apart = false;  // a reward whose truth differs from the measurement's
    for (int k = 0; k < 10600; ++k) {
      hold[4] = k % 3 == 0 ? 1 : 0;
      batch.step(f_d, hold);
      if (k == 5000) batch.reset(2);
      if (k % 97 != 0 && k < 10500) continue;
      batch.observe(lanes, lane_rewards);  // before signals(): the lanes' numbers
      for (std::size_t i = 0; i < n; ++i) {
        const EpisodeSignals& e = batch.signals(i);
        observation_row(e, &from_signals[i * kObservationSize]);
        ASSERT_EQ(bits(lane_rewards[i]), bits(force_tracking_reward(e))) << "episode " << i << " step " << k;
        apart = apart || e.truth().f_contact_N != e.measured.f_contact_N;
      }
      for (std::size_t j = 0; j < lanes.size(); ++j) {
        ASSERT_EQ(bits(lanes[j]), bits(from_signals[j])) << "row value " << j << " step " << k;
      }
      batch.observe(again, again_rewards);  // now from the signals
      ASSERT_EQ(again, lanes);
      ASSERT_EQ(again_rewards, lane_rewards);
    }
    EXPECT_EQ(apart, !sensors.empty());
    EXPECT_GT(batch.signals(0).measured.f_contact_N, 0.5);  // in contact
  }
}

TEST(EpisodeBatch, ADivergenceEndsTheEpisodeAtTheSimulatorsTimeWithItsCause) {
  // Front and right rotors only: the vehicle flips; the body-rate bound stops it.
  const Scenario s = builtin("paper-force", {"duration=5"});
  RotorReplayController replay({RotorInputRow{0.0, Vec4(6.0, 0.0, 6.0, 0.0)}});
  Recorder run;
  const BatchRunResult r = reference_run(s, run, &replay);
  ASSERT_TRUE(r.diverged.has_value());
  const Scenario scenarios[] = {s, builtin("paper-force", {"duration=5"})};
  EpisodeBatch batch(scenarios, BatchAction::kRotorThrusts);
  const std::vector<double> actions = {6.0, 0.0, 6.0, 0.0, 2.0, 2.0, 2.0, 2.0};
  while (batch.signals(0).end == EpisodeEnd::kRunning) batch.step(actions);
  EXPECT_EQ(batch.signals(0).end, EpisodeEnd::kDiverged);
  EXPECT_EQ(bits(batch.signals(0).measured.t_s), bits(r.diverged->time_s()));
  EXPECT_EQ(batch.divergence(0), r.diverged->cause());
  test::expect_identical(batch.summary(0), r.summary, "the diverged episode's summary");
  EXPECT_EQ(bits(*batch.summary(0).diverged_time_s), bits(r.diverged->time_s()));
  EXPECT_EQ(batch.signals(1).end, EpisodeEnd::kRunning) << "the other lane goes on";
  // An ended episode stays as it ended.
  const long long tick = batch.signals(0).tick;
  batch.step(actions);
  EXPECT_EQ(batch.signals(0).tick, tick);
  // A non-finite action ends only its episode.
  batch.reset(0);
  batch.step(std::vector<double>{std::numeric_limits<double>::quiet_NaN(), 1, 1, 1, 2, 2, 2, 2});
  EXPECT_EQ(batch.signals(0).end, EpisodeEnd::kDiverged);
  EXPECT_EQ(batch.divergence(0), "the action holds a non-finite rotor thrust");
  EXPECT_EQ(batch.signals(0).tick, 0);
}

TEST(EpisodeBatch, ScenariosThatCannotShareLanesAreRefusedWithTheKeyAndWhy) {
  const Scenario a = builtin("paper-force");
  const auto refused = [&](const Scenario& b, BatchAction action) -> std::string {
    const Scenario both[] = {a, b};
    try {
      EpisodeBatch batch(both, action, paper_law());
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_NE(refused(builtin("paper-force", {"vehicle.tool_offset=[0,0,0.1]"}),
                    BatchAction::kRotorThrusts)
                .find("episode 1 (scenario paper-force): vehicle.tool_offset"),
            std::string::npos);
  EXPECT_NE(refused(builtin("paper-force", {"control_dt=0.002"}), BatchAction::kRotorThrusts)
                .find("control_dt: 0.002 s, but the batch's is 0.001 s"),
            std::string::npos);
  EXPECT_NE(refused(builtin("force-robust"), BatchAction::kForceSetpoint).find("force_control.mode"),
            std::string::npos);
  EXPECT_EQ(refused(builtin("force-robust"), BatchAction::kRotorThrusts), "accepted");
  EpisodeBatch batch(std::vector<Scenario>{a}, BatchAction::kRotorThrusts);
  EXPECT_THROW(batch.reset(0, builtin("paper-force", {"vehicle.rotor.time_constant=0.02"})),
               std::invalid_argument);
  EXPECT_THROW(batch.step(std::vector<double>{1.0, 2.0}), std::invalid_argument);
}

}  // namespace
}  // namespace quadforce
