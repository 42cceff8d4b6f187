// The hybrid force-control mode (docs/controllers.md) on the paper's vehicle: what its parts
// are for, checked on closed-loop runs of the built-in force-robust scenario.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/engine/simulator.hpp"

namespace quadforce {
namespace {

Scenario robust(const std::vector<std::string>& sets) {
  return io::load_scenario(*io::builtin_source("force-robust"), sets);
}

/// The samples of a run (every control tick), kept in memory.
struct Recorder : SampleSink {
  std::vector<Sample> samples;
  void on_sample(const Sample& s) override { samples.push_back(s); }
};

struct RunResult {
  RunSummary summary;
  std::vector<Sample> samples;
};

RunResult run(const Scenario& s) {
  Recorder rec;
  const Simulator sim(s);
  const std::unique_ptr<Controller> c = controller_registry().make(s);
  RunResult r;
  r.summary = sim.run(*c, &rec);
  r.samples = std::move(rec.samples);
  return r;
}

/// Index of the first sample with a contact force.
std::size_t first_contact(const std::vector<Sample>& samples) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples[i].contact.normal_force_N > 0.0) return i;
  }
  return samples.size();
}

TEST(HybridForce, ReachesAnyCeilingInTheSearchBandAtTheContactSpeed) {
  // The guarded climb: whatever the true height within +-5 cm, contact is made, at about the
  // contact speed (0.02 m/s; the altitude loop lags its reference, so within 25 %).
  for (const char* height : {"4.95", "5.05"}) {
    SCOPED_TRACE(height);
    const RunResult r = run(robust({std::string("environment.surface.distance=") + height}));
    const std::size_t i = first_contact(r.samples);
    ASSERT_LT(i, r.samples.size());
    const double v_z = r.samples[i - 1].state.v_W_m_s.z();
    EXPECT_NEAR(v_z, 0.02, 0.005);
  }
}

TEST(HybridForce, ACeilingAboveTheBandIsNeverTouchedAndTheClimbStopsAtTheReference) {
  const RunResult r = run(robust({"environment.surface.distance=5.5"}));
  EXPECT_FALSE(r.summary.contact_time_s.has_value());
  EXPECT_EQ(r.summary.status, EpisodeStatus::kNoContact);
  // references.z = 5.13 m: the reference stops there, and the PID holds it.
  EXPECT_NEAR(r.summary.final_z_m, 5.13, 1e-3);
}

TEST(HybridForce, TheForceSettlesWithinTwoSecondsOfContactFromFoamToConcrete) {
  // The targets on the corners of the map: settled (in the 5 % band to the end, the yaw
  // turn included) within 2 s of first contact, impact peak <= 1.3 f_d, no contact lost.
  for (const char* k : {"100", "100000"}) {
    for (const char* height : {"4.95", "5.05"}) {
      SCOPED_TRACE(std::string(k) + " N/m at " + height + " m");
      const RunResult r = run(robust({std::string("environment.surface.stiffness=") + k,
                                std::string("environment.surface.distance=") + height}));
      EXPECT_EQ(r.summary.status, EpisodeStatus::kOk);
      ASSERT_TRUE(r.summary.force_settling_after_contact_s && r.summary.impact_peak_force_N);
      EXPECT_LT(*r.summary.force_settling_after_contact_s, 2.0);
      EXPECT_LE(*r.summary.impact_peak_force_N, 1.3 * 5.0);
      EXPECT_EQ(r.summary.contact_losses, 0);
      EXPECT_LT(r.summary.max_tilt_rad, 0.05);
      const std::size_t i = first_contact(r.samples);
      for (std::size_t j = i; j < r.samples.size(); ++j) {
        ASSERT_GT(r.samples[j].contact.normal_force_N, 0.0) << "contact lost at t = "
                                                            << r.samples[j].t_s;
      }
    }
  }
}

TEST(HybridForce, TheFeedForwardStartsFromZero) {
  // Bumpless: without the contact damping (which acts on the impact velocity from the first
  // tick, on purpose), the commanded thrust at engagement moves by the altitude loop's small
  // reaction only, not by a step of f_d: the ramp adds f_d dt / T_ramp = 5 N * 1 ms / 0.3 s.
  const RunResult r = run(robust({"force_control.hybrid.damping_ratio=0"}));
  const std::size_t i = first_contact(r.samples);
  ASSERT_LT(i + 1, r.samples.size());
  const double step_N = r.samples[i + 1].control.U[0] - r.samples[i].control.U[0];
  EXPECT_LT(std::abs(step_N), 0.1 * 5.0);
}

TEST(HybridForce, FixedStiffnessFarFromTheTruthIsSlowerThanTheEstimate) {
  // What the estimator buys: with k^ fixed at the prior (1000 N/m) on a 100 N/m foam, the
  // reference sits f_d (1/k^ - 1/k_e) = 4.5 cm short of the equilibrium and only the residual
  // loop (tau = 0.5 s, started 1.5 N short) brings the force in; online it settles sooner.
  const RunResult online = run(robust({"environment.surface.stiffness=100"}));
  const RunResult fixed = run(robust({"environment.surface.stiffness=100", "force_control.hybrid.stiffness=fixed"}));
  ASSERT_TRUE(online.summary.force_settling_after_contact_s &&
              fixed.summary.force_settling_after_contact_s);
  EXPECT_LT(*online.summary.force_settling_after_contact_s,
            *fixed.summary.force_settling_after_contact_s);
}

TEST(HybridForce, ParametersTheLawCannotUseAreRefusedByName) {
  // Refused by the loader (the controller's own checks, kinds/scenario_check.hpp), at the key,
  // as `validate` and `run` refuse them.
  const auto message = [](const std::vector<std::string>& sets) {
    try {
      (void)controller_registry().make(robust(sets));
    } catch (const io::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message({"force_control.hybrid.contact_speed=1"}),
            "--set force_control.hybrid.contact_speed=1: force_control.hybrid.contact_speed: "
            "expected at most force_control.hybrid.approach_speed (m/s): the climb slows down "
            "to it; approach_speed = 0.5 m/s, got 1 m/s");
  EXPECT_NE(message({"force_control.hybrid.residual_time_constant=0.5"})
                .find("force_control.hybrid.residual_time_constant: expected more than the lead "
                      "kd/kp"),
            std::string::npos);
  EXPECT_NE(message({"force_control.engage.mode=always"})
                .find("force_control.engage.mode: expected on_contact with mode hybrid"),
            std::string::npos);
  EXPECT_EQ(message({}), "accepted");
  // The controller itself still refuses them when built from parameters made in code.
  Scenario s = robust({});
  s.force_control.hybrid.contact_speed_m_s = 1.0;
  try {
    (void)controller_registry().make(s);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "PaperController: force_control.hybrid.contact_speed: expected at most "
              "force_control.hybrid.approach_speed (m/s): the climb slows down to it");
  }
}

}  // namespace
}  // namespace quadforce
