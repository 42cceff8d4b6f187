// The run status and the metrics of issue 16 on whole runs whose behaviour is known from their
// physics: a ceiling out of reach, an undamped force filter, an undamped altitude loop, a
// decaying oscillation, and rotor commands outside the thrust limits for a known time.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "quadforce/control/rotor_replay.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/engine/simulator.hpp"

namespace quadforce {
namespace {

Scenario builtin(const std::string& name, const std::vector<std::string>& sets) {
  return io::load_scenario(*io::builtin_source(name), sets);
}

BatchRunResult simulate(const Scenario& s) {
  PaperController c(paper_controller_params(s));
  return Simulator(s).simulate(c, nullptr);
}

TEST(RunStatus, ACeilingOutOfReachIsNoContactWithNullImpact) {
  // The altitude reference ends at 5 m; a ceiling at 6 m is never reached.
  const RunSummary r = simulate(builtin("paper-force", {"environment.surface.distance=6"})).summary;
  EXPECT_EQ(r.status, EpisodeStatus::kNoContact);
  EXPECT_FALSE(r.contact_time_s);
  EXPECT_FALSE(r.impact_peak_force_N);
  EXPECT_FALSE(r.impact_peak_time_s);
  EXPECT_FALSE(r.force_settling_after_contact_s);
  EXPECT_FALSE(r.force_settling_time_from_start_s);  // f = 0 is outside the band around 5 N
  EXPECT_EQ(r.peak_force_N, 0.0);
  EXPECT_EQ(r.contact_losses, 0);
  // f = 0 against f_d = 5 N over the whole final window: an RMS error of exactly 5 N.
  ASSERT_TRUE(r.force_rms_error_N && r.final_force_N);
  EXPECT_EQ(*r.force_rms_error_N, 5.0);
  EXPECT_EQ(*r.final_force_N, 0.0);
}

TEST(RunStatus, AnUndampedForceFilterIsUnstableAndBounces) {
  // b = 0: Q(s) = 1 / (a s^2 + k) has its poles on the imaginary axis; the force loop rings
  // with a growing envelope and the tool leaves the ceiling on every swing.
  const RunSummary r = simulate(builtin("paper-force", {"force_control.filter.b=0"})).summary;
  EXPECT_EQ(r.status, EpisodeStatus::kUnstable);
  EXPECT_FALSE(r.force_settling_after_contact_s);
  EXPECT_FALSE(r.force_settling_time_from_start_s);
  // Every swing off the ceiling is a contact loss and two sign changes of f - f_d.
  EXPECT_GT(r.contact_losses, 50);
  EXPECT_GE(r.force_error_zero_crossings, 2 * r.contact_losses);
  ASSERT_TRUE(r.force_rms_error_N);
  EXPECT_GT(*r.force_rms_error_N, 0.05 * 5.0);
}

TEST(RunStatus, ADecayingOscillationIsOk) {
  // b = 1 instead of 400: a lightly damped filter; the force rings after the impact (many
  // zero crossings) but its envelope decays, and it settles.
  const RunSummary r = simulate(builtin("paper-force", {"force_control.filter.b=1"})).summary;
  EXPECT_EQ(r.status, EpisodeStatus::kOk);
  EXPECT_GT(r.force_error_zero_crossings, 20);
  ASSERT_TRUE(r.force_settling_after_contact_s);
  EXPECT_LT(*r.force_settling_after_contact_s, 40.0);  // faster than the paper's b = 400
}

TEST(RunStatus, AnUndampedAltitudeLoopIsUnstable) {
  // kd = 0, ki = 0: u_z = kp (z_d - z) on a double integrator, poles +-j sqrt(kp): the
  // altitude swings around its reference without decaying (f_d = 0: not a force task).
  const RunSummary r =
      simulate(builtin("paper-altitude", {"controller.altitude={kp: 20, ki: 0, kd: 0}"})).summary;
  EXPECT_EQ(r.status, EpisodeStatus::kUnstable);
  // The paper's gains damp it: the same run is ok.
  EXPECT_EQ(simulate(builtin("paper-altitude", {})).summary.status, EpisodeStatus::kOk);
}

TEST(RunStatus, TooShortForTheWindowsIsNotJudged) {
  // duration < 2 W: the undamped loop above is not called unstable.
  const RunSummary r =
      simulate(builtin("paper-altitude", {"controller.altitude={kp: 20, ki: 0, kd: 0}",
                                          "metrics.oscillation_window=11"}))
          .summary;
  EXPECT_EQ(r.status, EpisodeStatus::kOk);
}

TEST(RunStatus, ADivergedRunKeepsItsMetricsUpToTheDivergence) {
  // The 1000 N/m ceiling at 5 m, the distance bound 5.003 m: pressing 3 mm into the ceiling
  // (3 N of 5) leaves the envelope after first contact.
  const BatchRunResult d = simulate(builtin("paper-force", {"envelope.max_distance=5.003"}));
  ASSERT_TRUE(d.diverged);
  const RunSummary& r = d.summary;
  EXPECT_EQ(r.status, EpisodeStatus::kDiverged);
  ASSERT_TRUE(r.diverged_time_s && r.contact_time_s);
  EXPECT_EQ(*r.diverged_time_s, d.diverged->time_s());
  EXPECT_EQ(r.diverged_cause, d.diverged->cause());
  EXPECT_GT(*r.diverged_time_s, *r.contact_time_s);
  EXPECT_GT(r.peak_force_N, 0.0);
  EXPECT_FALSE(r.force_settling_after_contact_s);  // it did not stay to the end
  EXPECT_FALSE(r.final_force_N);  // the run never reached its final window
  EXPECT_NEAR(double(r.physics_steps) * 1e-3, *r.diverged_time_s, 1e-9);
}

TEST(RunMetrics, RotorSaturationTimeIsTheTimeOfClippedCommands) {
  // Open loop: 5 N per rotor above thrust_max = 4 N for t in [0, 1.2 s), then 2 N inside the
  // limits: 1200 clipped 1 ms steps, 1.2 s by hand. The last tick (t = 2 s) starts no step.
  const Scenario s = builtin("paper-force", {"duration=2", "vehicle.rotor.thrust_max=4",
                                             "vehicle.rotor.thrust_min=0"});
  RotorReplayController replay({{0.0, Vec4::Constant(5.0)}, {1.2, Vec4::Constant(2.0)}});
  const RunSummary r = Simulator(s).simulate(replay, nullptr).summary;
  EXPECT_NEAR(r.rotor_saturation_s, 1.2, 1e-12);
  // A command inside the limits all the run: none.
  RotorReplayController inside({{0.0, Vec4::Constant(2.0)}});
  EXPECT_EQ(Simulator(s).simulate(inside, nullptr).summary.rotor_saturation_s, 0.0);
  // Below thrust_min counts too: 2 N under a 3 N floor for the whole 2 s.
  const Scenario floor = builtin("paper-force", {"duration=2", "vehicle.rotor.thrust_min=3"});
  EXPECT_NEAR(Simulator(floor).simulate(inside, nullptr).summary.rotor_saturation_s, 2.0, 1e-12);
}

TEST(RunMetrics, TheImpactWindowBoundsTheImpactPeak) {
  // paper-force's impact peak (8.8 N) comes 38 ms after first contact: a 10 ms window
  // misses it and holds a smaller force; the peak over the run is unchanged.
  const RunSummary wide = simulate(builtin("paper-force", {"duration=12"})).summary;
  const RunSummary narrow =
      simulate(builtin("paper-force", {"duration=12", "metrics.impact_window=0.01"})).summary;
  ASSERT_TRUE(wide.impact_peak_force_N && narrow.impact_peak_force_N && wide.contact_time_s);
  EXPECT_LT(*narrow.impact_peak_force_N, *wide.impact_peak_force_N);
  EXPECT_LE(*narrow.impact_peak_time_s, *wide.contact_time_s + 0.01);
  EXPECT_EQ(narrow.peak_force_N, wide.peak_force_N);
}

}  // namespace
}  // namespace quadforce
