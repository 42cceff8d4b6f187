// Closed-loop checks of the two paper studies, run from the shipped scenario files.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/trajectory_csv.hpp"

namespace quadforce {
namespace {

Scenario builtin(const std::string& name, const std::vector<std::string>& sets = {}) {
  return io::load_scenario(*io::builtin_source(name), sets);
}

struct Recorder final : SampleSink {
  std::vector<Sample> samples;
  void on_sample(const Sample& s) override { samples.push_back(s); }
};

RunSummary run(const Scenario& s, Recorder* rec) {
  PaperController c(paper_controller_params(s));
  return Simulator(s).run(c, rec);
}

double z_at(const Recorder& rec, double t) {
  for (const Sample& s : rec.samples) {
    if (s.t_s >= t - 1e-12) return s.state.p_W_m.z();
  }
  return rec.samples.back().state.p_W_m.z();
}

TEST(PaperAltitude, ClimbsTo498ThenTo5mAfterTheTenSecondStep) {
  Recorder rec;
  const Scenario s = builtin("paper-altitude");
  const RunSummary r = run(s, &rec);
  // First stage: the PD loop (wn = sqrt(20), zeta = 0.89) has settled to 4.98 m well before 10 s.
  EXPECT_NEAR(z_at(rec, 9.9), 4.98, 1e-3);
  EXPECT_FALSE(r.contact_time_s && *r.contact_time_s < 10.0);
  // Second stage: at 5 m, the ceiling height; the derivative kick of the literal eq. (5) takes
  // it a little into the 1000 N/m ceiling (penetration under 1 mm) and it comes back.
  EXPECT_NEAR(r.final_z_m, 5.0, 1e-4);
  EXPECT_LT(r.max_penetration_m, 1e-3);
  EXPECT_LT(r.max_tilt_rad, 1e-9);  // no lateral excitation: it stays level
}

TEST(PaperForce, TouchesJustAfterTenSecondsAndNeverPulls) {
  Recorder rec;
  const RunSummary r = run(builtin("paper-force", {"duration=12"}), &rec);
  ASSERT_TRUE(r.contact_time_s.has_value());
  EXPECT_GT(*r.contact_time_s, 10.0);
  EXPECT_LT(*r.contact_time_s, 10.1);
  // The impact peak is the largest sampled force in the first second of contact.
  double largest = 0.0;
  for (const Sample& s : rec.samples) {
    if (s.t_s <= *r.contact_time_s + 1.0) largest = std::max(largest, s.contact.normal_force_N);
  }
  ASSERT_TRUE(r.impact_peak_force_N.has_value());
  EXPECT_EQ(*r.impact_peak_force_N, largest);  // output.dt = physics_dt here: same ticks
  ASSERT_TRUE(r.impact_peak_time_s.has_value());
  EXPECT_GT(*r.impact_peak_time_s, *r.contact_time_s);
  // The impact bounces the tool off the ceiling once (8.8 N at 10.046 s, free again at about
  // 10.12 s): contact_losses counts the ticks where f > 0 turned into f = 0 after first contact,
  // the same ticks as the samples here.
  long long losses = 0;
  for (std::size_t i = 1; i < rec.samples.size(); ++i) {
    losses += rec.samples[i - 1].t_s >= *r.contact_time_s &&
              rec.samples[i - 1].contact.normal_force_N > 0.0 &&
              rec.samples[i].contact.normal_force_N == 0.0;
  }
  EXPECT_EQ(losses, 1);
  EXPECT_EQ(r.contact_losses, losses);
  for (const Sample& s : rec.samples) {
    ASSERT_GE(s.contact.normal_force_N, 0.0) << "t = " << s.t_s;
    if (s.contact.penetration_m <= 0.0) {
      ASSERT_EQ(s.contact.normal_force_N, 0.0) << "t = " << s.t_s;
    }
  }
}

TEST(PaperForce, ConvergesToFiveNewtonsWithTheSteadyPenetrationFdOverKe) {
  // With the paper's gains the slow filter pole (b/k = 400 s) over the loop's contact
  // stiffness (about 30 N/m) sets a ~13 s time constant: the 5 % band is entered for good at
  // about 50 s (README, "The paper's studies"), so this test runs 80 s.
  Recorder rec;
  const Scenario s = builtin("paper-force", {"duration=80", "output.dt=0.1"});
  const RunSummary r = run(s, &rec);
  ASSERT_TRUE(r.force_settling_time_from_start_s.has_value());
  EXPECT_GT(*r.force_settling_time_from_start_s, 18.0);  // slower than the paper's 18 s
  EXPECT_LT(*r.force_settling_time_from_start_s, 60.0);
  // Measured from first contact: a first-order approach with tau ~= 13 s enters a 5 % band
  // after ln(1 / 0.05) tau = 3.0 tau ~= 39 s; tau is known to about 15 %, hence 33 to 45 s.
  ASSERT_TRUE(r.force_settling_after_contact_s.has_value());
  EXPECT_GT(*r.force_settling_after_contact_s, 33.0);
  EXPECT_LT(*r.force_settling_after_contact_s, 45.0);
  EXPECT_DOUBLE_EQ(*r.force_settling_after_contact_s,
                   *r.force_settling_time_from_start_s - *r.contact_time_s);
  EXPECT_EQ(r.status, EpisodeStatus::kOk);
  ASSERT_TRUE(r.final_force_N.has_value());
  EXPECT_NEAR(*r.final_force_N, 5.0, 0.05 * 5.0);
  // Settled: the RMS error over the last second is inside the band.
  ASSERT_TRUE(r.force_rms_error_N.has_value());
  EXPECT_LT(*r.force_rms_error_N, 0.05 * 5.0);
  const double penetration = rec.samples.back().contact.penetration_m;
  EXPECT_NEAR(penetration, 5.0 / 1000.0, 0.05 * 5.0 / 1000.0);
  EXPECT_NEAR(rec.samples.back().contact.normal_force_N, 1000.0 * penetration, 1e-9);
}

TEST(PaperForce, TracksTheYawTurnWhilePressing) {
  Recorder rec;
  const RunSummary r = run(builtin("paper-force"), &rec);
  const Sample& last = rec.samples.back();
  EXPECT_NEAR(last.euler.yaw_rad, last.references.yaw_rad, 1e-3);
  EXPECT_LT(r.yaw_rmse_rad, 1e-3);
  EXPECT_GT(last.contact.normal_force_N, 0.0);  // still pressing after the turn
}

TEST(PaperForce, SameScenarioGivesTheSameTrajectoryBytes) {
  const Scenario s = builtin("paper-force", {"duration=11"});
  std::string first;
  for (int i = 0; i < 2; ++i) {
    io::TrajectoryCsv csv;
    PaperController c(paper_controller_params(s));
    Simulator(s).run(c, &csv);
    if (i == 0) {
      first = csv.text();
    } else {
      EXPECT_EQ(csv.text(), first);
    }
  }
}

}  // namespace
}  // namespace quadforce

namespace quadforce {
namespace {

TEST(PaperForceDamped, ImpactPeakIsThePapersWithinTheFitTolerance) {
  // scripts/reproduce.py fits the damping by bisection until |peak - 37 N| < 0.05 N.
  const RunSummary r = run(builtin("paper-force-damped", {"duration=12"}), nullptr);
  ASSERT_TRUE(r.impact_peak_force_N.has_value());
  EXPECT_NEAR(*r.impact_peak_force_N, 37.0, 0.05);
  ASSERT_TRUE(r.contact_time_s.has_value());
  EXPECT_LT(*r.contact_time_s, 10.1);
}

}  // namespace
}  // namespace quadforce
