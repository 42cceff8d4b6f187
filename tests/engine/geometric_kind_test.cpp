// controller.kind geometric in whole runs (Simulator): a position step against its linear
// design, pressing the paper's ceiling with 5 N through the force loop along the normal (the
// paper's force-error mode with an integral admittance, and the hybrid mode), four lanes
// against their lone runs and the virtual update bit for bit, and the keys it refuses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/kinds/scenario_check.hpp"
#include "support/summaries.hpp"

namespace quadforce {
namespace {

/// The paper's vehicle and ceiling (z = 5 m, 1000 N/m), the geometric kind at its defaults.
const char* const kBase = R"(
name: geometric
duration: 8.0
physics_dt: 0.001
control_dt: 0.001
output: {dt: 0.001}
vehicle: {mass: 1.0, arm_length: 0.25, inertia: [0.0128, 0.0128, 0.0232], yaw_moment_coefficient: 0.0383}
controller:
  kind: geometric
)";

io::ScenarioSource source(const std::string& rest) {
  return {"geometric kind test", std::string(kBase) + rest, "geometric"};
}

/// Hovering at 2 m, far below the ceiling, no force task.
const char* const kHover = R"(force_control: {mode: none}
references:
  z: 2.0
initial:
  position: [0.0, 0.0, 2.0]
)";

/// Climbing from 4.8 m to the ceiling at 5 m and pressing it with 5 N.
const char* const kPress = R"(references:
  z:
    initial: 4.8
    changes:
      - {time: 1.0, value: 5.01, ramp: 2.0}
  force: 5.0
initial:
  position: [0.0, 0.0, 4.8]
)";

struct Recorder final : SampleSink {
  std::vector<Sample> samples;
  void on_sample(const Sample& s) override { samples.push_back(s); }
};

struct Outcome {
  BatchRunResult result;
  std::vector<Sample> samples;
};

Outcome run(const io::ScenarioSource& src, const std::vector<std::string>& sets) {
  const Scenario s = io::load_scenario(src, sets);
  const std::unique_ptr<Controller> c = controller_registry().make(s);
  Outcome r;
  Recorder rec;
  r.result = controller_registry().simulate(Simulator(s), *c, &rec);
  r.samples = std::move(rec.samples);
  EXPECT_FALSE(r.result.diverged.has_value());
  return r;
}

TEST(GeometricKind, IsRegisteredWithItsGainsAndALaw) {
  ControllerRegistry& registry = controller_registry();
  ASSERT_TRUE(registry.contains("geometric"));
  std::vector<std::string> names;
  for (const ControllerParam& p : registry.params("geometric")) names.push_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"k_x", "k_v", "k_r", "k_omega", "max_tilt"}));
  EXPECT_NE(registry.compiled_law("geometric"), nullptr);
}

TEST(GeometricKind, APositionStepFollowsItsCascadeDesignWithinTenPercent) {
  // 0.2 m along x at 1 s (the tilt stays below max_tilt: atan(16 x 0.2 / 9.81) = 0.32 rad). With
  // the attitude loop as w_R^2 / (s + w_R)^2 (w_R = 20 rad/s) in front of m x'' = -k_x e - k_v x'
  // (w_x = 4 rad/s, zeta = 1), the linear cascade's unit step response has no overshoot, a
  // 10-90 % rise time of 0.798 s and settles within 2 % at 1.547 s after the step (integrated
  // numerically; the attitude taken as instantaneous it would be 0.84 s and 1.46 s).
  const Outcome r = run(source(kHover), {"references.x={initial: 0.0, changes: [{time: 1.0, value: 0.2}]}"});
  double peak = 0.0, t10 = -1.0, t90 = -1.0, last_out = 0.0, max_z_error = 0.0, max_y = 0.0;
  for (const Sample& s : r.samples) {
    if (s.t_s < 1.0) continue;
    const double y = s.state.p_W_m.x() / 0.2;
    peak = std::max(peak, y);
    if (t10 < 0.0 && y >= 0.1) t10 = s.t_s;
    if (t90 < 0.0 && y >= 0.9) t90 = s.t_s;
    if (std::abs(y - 1.0) > 0.02) last_out = s.t_s;
    max_z_error = std::max(max_z_error, std::abs(s.state.p_W_m.z() - 2.0));
    max_y = std::max(max_y, std::abs(s.state.p_W_m.y()));
  }
  std::printf("step: overshoot %.4f, rise %.4f s, settled (2 %%) %.4f s after, |z - 2| <= %.4g m\n",
              peak - 1.0, t90 - t10, last_out - 1.0, max_z_error);
  EXPECT_LT(peak - 1.0, 0.01);
  EXPECT_NEAR(t90 - t10, 0.798, 0.0798);
  EXPECT_NEAR(last_out - 1.0, 1.547, 0.1547);
  // While the attitude lags, the thrust's vertical part (F_d . R e3) (R e3)_z falls short of
  // m g by at most |F_d| (1 - cos(tilt error)); bounded by the tilt's change: below 1 cm.
  EXPECT_LT(max_z_error, 0.01);
  EXPECT_LT(max_y, 1e-9);  // nothing asks for y
  const Sample& last = r.samples.back();
  EXPECT_NEAR(last.state.p_W_m.x(), 0.2, 1e-5);
}

/// The ceiling press with the force loop's keys `force_control`.
Outcome press(const std::string& force_control, const std::vector<std::string>& sets = {}) {
  std::vector<std::string> all{"duration=15", "force_control=" + force_control};
  all.insert(all.end(), sets.begin(), sets.end());
  return run(source(kPress), all);
}

TEST(GeometricKind, PressesTheCeilingWithFiveNewtonsThroughThePapersForceErrorLoop) {
  // Q(s) = 1 / (s^2 + 20 s): an integral admittance (k = 0), so the force error vanishes; along
  // n = (0, 0, -1) the loop is the paper's on the altitude. The loop's stiffness is k_x in series
  // with k_e, k_s = 16 x 1000 / 1016 = 15.7 N/m; the force error decays with b / k_s = 1.27 s: in
  // the 5 % band within 3 time constants (4 s) of contact, for good by the 10 s checked here.
  const Outcome r = press("{mode: force_error, filter: {a: 1.0, b: 20.0, k: 0.0}, engage: {mode: on_contact, threshold: 0.0}}");
  const RunSummary& m = r.result.summary;
  std::printf("ceiling force_error: status %s, contact %.3f s, settled %.3f s, final %.5f N\n",
              status_name(m.status), m.contact_time_s.value_or(-1.0),
              m.force_settling_time_from_start_s.value_or(-1.0), m.final_force_N.value_or(-1.0));
  EXPECT_EQ(m.status, EpisodeStatus::kOk);
  ASSERT_TRUE(m.contact_time_s.has_value());
  ASSERT_TRUE(m.force_settling_time_from_start_s.has_value());
  EXPECT_LT(*m.force_settling_time_from_start_s, 10.0);
  EXPECT_NEAR(m.final_force_N.value_or(0.0), 5.0, 0.01 * 5.0);
  // The signals: z_cmd is the reference along -n, here the altitude, z_c its correction.
  const Sample& last = r.samples.back();
  EXPECT_NEAR(last.control.z_cmd_m, 5.01 + last.control.z_c_m, 1e-12);
  EXPECT_TRUE(last.control.force_control_engaged);
  // The push is along the normal only: level, and no horizontal motion.
  EXPECT_LT(m.max_tilt_rad, 1e-9);
}

TEST(GeometricKind, PressesTheCeilingWithFiveNewtonsThroughTheHybridMode) {
  // The hybrid mode along n: the guarded approach, then f_r as a force along -n added to F_d,
  // the reference at the estimated equilibrium and the integral on the residual (tau = 1 s).
  const Outcome r = press("{mode: hybrid}");
  const RunSummary& m = r.result.summary;
  std::printf("ceiling hybrid: status %s, contact %.3f s, settled %.3f s, final %.5f N, peak %.3f N\n",
              status_name(m.status), m.contact_time_s.value_or(-1.0),
              m.force_settling_time_from_start_s.value_or(-1.0), m.final_force_N.value_or(-1.0),
              m.peak_force_N);
  EXPECT_EQ(m.status, EpisodeStatus::kOk);
  ASSERT_TRUE(m.force_settling_time_from_start_s.has_value());
  EXPECT_NEAR(m.final_force_N.value_or(0.0), 5.0, 0.01 * 5.0);
}

TEST(GeometricKind, FourLanesEqualTheirLoneRunsAndTheVirtualUpdateBitForBit) {
  std::vector<Scenario> scenarios;
  const std::string force =
      "force_control={mode: force_error, filter: {a: 1.0, b: 20.0, k: 0.0}}";
  for (const char* k_x : {"16", "12", "20", "25"}) {
    scenarios.push_back(io::load_scenario(source(kPress), {"duration=6", force,
                                                           std::string("controller.params.k_x=") + k_x}));
  }
  std::vector<Simulator> sims(scenarios.begin(), scenarios.end());
  std::vector<const Simulator*> pointers;
  for (const Simulator& s : sims) pointers.push_back(&s);
  const CompiledLaw& law = *controller_registry().compiled_law("geometric");
  ASSERT_TRUE(controller_registry().share_lanes(sims[0], sims[3]));
  const std::vector<BatchRunResult> lanes = law.simulate_lanes(pointers);
  ASSERT_EQ(lanes.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const BatchRunResult alone = law.simulate(sims[i], nullptr);
    const std::unique_ptr<Controller> c = controller_registry().make(scenarios[i]);
    const BatchRunResult virtual_run = sims[i].simulate(*c, nullptr);
    test::expect_identical(lanes[i].summary, alone.summary, "lane " + std::to_string(i));
    test::expect_identical(virtual_run.summary, alone.summary, "virtual " + std::to_string(i));
    EXPECT_TRUE(alone.summary.contact_time_s.has_value());
  }
}

TEST(GeometricKind, RefusesThePaperKindsKeysAndBadGains) {
  const auto issue_key = [](const std::vector<std::string>& sets) -> std::string {
    try {
      (void)io::load_scenario(source(kHover), sets);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  const auto refused_at = [&](const std::vector<std::string>& sets, const std::string& key) {
    const std::string message = issue_key(sets);
    EXPECT_NE(message.find(key), std::string::npos) << key << ": " << message;
  };
  refused_at({"controller.altitude.kp=10"}, "controller.altitude");
  refused_at({"controller.roll.kd=1"}, "controller.roll");
  refused_at({"controller.derivative=measurement"}, "controller.derivative");
  refused_at({"controller.horizontal=position"}, "controller.horizontal");
  refused_at({"references.pitch=0.1"}, "references.pitch");
  refused_at({"controller.params.k_x=0"}, "controller.params.k_x");
  refused_at({"controller.params.max_tilt=1.6"}, "controller.params.max_tilt");
  refused_at({"controller.params.k_p=1"}, "controller.params.k_p");
  refused_at({"gravity=0"}, "gravity");
  refused_at({"force_control.mode=hybrid", "force_control.hybrid.contact_speed=0"},
             "force_control.hybrid.contact_speed");
  EXPECT_EQ(issue_key({"controller.params.k_x=20", "references.x=0.5", "references.yaw=1"}), "");
}

}  // namespace
}  // namespace quadforce
