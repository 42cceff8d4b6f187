// The position loop (controller.horizontal position) in whole runs: its step response against
// the linear design s^2 + kd s + kp, its tilt limit and anti-windup over a long move, its
// lanes against its lone runs, and the keys that belong to it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/model/math.hpp"

namespace quadforce {
namespace {

/// Hover at 2 m under the paper's ceiling at 5 m, the paper's attitude gains, position loop on.
io::ScenarioSource hover_source() {
  return {"position-step test", R"(
name: position-step
duration: 10.0
physics_dt: 0.001
control_dt: 0.001
output: {dt: 0.001}
vehicle: {mass: 1.0, arm_length: 0.25, inertia: [0.0128, 0.0128, 0.0232], yaw_moment_coefficient: 0.0383}
controller:
  derivative: error
  horizontal: position
  altitude: {kp: 20.0, ki: 0.0, kd: 8.0}
  roll: {kp: 10.0, ki: 0.0, kd: 4.0}
  pitch: {kp: 10.0, ki: 0.0, kd: 4.0}
  yaw: {kp: 20.0, ki: 0.0, kd: 4.0}
force_control: {mode: none}
references:
  z: 2.0
initial:
  position: [0.0, 0.0, 2.0]
)", "position-step"};
}

struct Recorder final : SampleSink {
  std::vector<Sample> samples;
  void on_sample(const Sample& s) override { samples.push_back(s); }
};

std::vector<Sample> run(const std::vector<std::string>& sets) {
  const Scenario s = io::load_scenario(hover_source(), sets);
  const std::unique_ptr<Controller> c = controller_registry().make(s);
  Recorder rec;
  const BatchRunResult r = Simulator(s).simulate(*c, &rec);
  EXPECT_FALSE(r.diverged.has_value());
  return rec.samples;
}

/// Overshoot (fraction of the step) and 10-90 % rise time (s) of a response y(t) to a unit step
/// at t0.
struct StepMetrics {
  double overshoot, rise_time_s;
};
template <class Y>
StepMetrics step_metrics(const std::vector<double>& t, Y y, double t0) {
  double peak = 0.0, t10 = -1.0, t90 = -1.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] < t0) continue;
    const double v = y(k);
    peak = std::max(peak, v);
    if (t10 < 0.0 && v >= 0.1) t10 = t[k];
    if (t90 < 0.0 && v >= 0.9) t90 = t[k];
  }
  return {peak - 1.0, t90 - t10};
}

TEST(PositionLoop, AStepFollowsTheLinearDesignWithinTenPercent) {
  // Attitude taken as instantaneous, x'' = kp (r - x) - kd x': X/R = kp / (s^2 + kd s + kp).
  // The defaults kp = 4, kd = 2.8: w_n = 2 rad/s, zeta = 0.7.
  const double wn = 2.0, zeta = 0.7;
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  const auto analytic = [&](double t) {
    return 1.0 - std::exp(-zeta * wn * t) *
                     (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t));
  };
  std::vector<double> ta;
  for (int k = 0; k <= 9000; ++k) ta.push_back(1.0 + 1e-3 * k);
  const StepMetrics design = step_metrics(ta, [&](std::size_t k) { return analytic(ta[k] - 1.0); }, 1.0);
  ASSERT_NEAR(design.overshoot, std::exp(-zeta * kPi / std::sqrt(1.0 - zeta * zeta)), 1e-5);

  // A 0.2 m step of x at 1 s, heading 0; then of y with the vehicle turned a quarter (the loop
  // rotates the acceleration into the heading frame: y is then its forward axis).
  struct Case {
    const char* name;
    std::vector<std::string> sets;
    int axis;
  };
  const Case cases[] = {
      {"x, yaw 0", {"references.x={initial: 0.0, changes: [{time: 1.0, value: 0.2}]}"}, 0},
      {"y, yaw pi/2",
       {"references.y={initial: 0.0, changes: [{time: 1.0, value: 0.2}]}",
        "references.yaw=1.5707963267948966", "initial.attitude=[0, 0, 1.5707963267948966]"},
       1},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::vector<Sample> samples = run(c.sets);
    std::vector<double> t;
    for (const Sample& s : samples) t.push_back(s.t_s);
    const StepMetrics m = step_metrics(
        t, [&](std::size_t k) { return samples[k].state.p_W_m[c.axis] / 0.2; }, 1.0);
    EXPECT_NEAR(m.overshoot, design.overshoot, 0.1 * design.overshoot);
    EXPECT_NEAR(m.rise_time_s, design.rise_time_s, 0.1 * design.rise_time_s);
    // The other axis and the altitude stay where they were.
    double cross = 0.0, dz = 0.0;
    for (const Sample& s : samples) {
      cross = std::max(cross, std::abs(s.state.p_W_m[1 - c.axis]));
      dz = std::max(dz, std::abs(s.state.p_W_m.z() - 2.0));
    }
    EXPECT_LT(cross, 1e-3);
    EXPECT_LT(dz, 1e-3);
    RecordProperty(std::string(c.name) + " overshoot", std::to_string(m.overshoot));
  }
}

/// The peak of x for a point mass x'' = a under the position law with a tilt limit (the
/// attitude taken as instantaneous), stepped by 5 m at 1 s: with the integral frozen while the
/// limit clips, or integrating on (windup).
double point_mass_peak(double ki, double max_tilt, bool freeze) {
  const double dt = 1e-3, a_max = 9.81 * std::tan(max_tilt);
  double x = 0.0, v = 0.0, integral = 0.0, peak = 0.0;
  for (int k = 0; k < 15000; ++k) {
    const double e = (k * dt >= 1.0 ? 5.0 : 0.0) - x;
    const double next = integral + e * dt;
    double a = 4.0 * e + ki * next - 2.8 * v;
    const bool clipped = std::abs(a) > a_max;
    if (clipped) a = std::copysign(a_max, a);
    if (!(clipped && freeze)) integral = next;
    v += a * dt;
    x += v * dt;
    peak = std::max(peak, x);
  }
  return peak;
}

TEST(PositionLoop, ALongMoveKeepsTheTiltLimitAndTheIntegralDoesNotWindUp) {
  // 5 m away under a 0.2 rad limit: the loop clips for seconds. The saturated PD overshoots by
  // itself (0.62 m in the point-mass model); an integral that ran on while clipped would add
  // 2.5 m more, frozen it adds 0.18 m. The whole run follows the point-mass model.
  const double frozen = point_mass_peak(1.0, 0.2, true);
  ASSERT_GT(point_mass_peak(1.0, 0.2, false) - frozen, 2.0);  // the windup the freeze avoids
  for (const double ki : {0.0, 1.0}) {
    SCOPED_TRACE("ki " + std::to_string(ki));
    const std::vector<Sample> samples =
        run({"references.x={initial: 0.0, changes: [{time: 1.0, value: 5.0}]}",
             "controller.position={kp: 4.0, ki: " + std::to_string(ki) + ", kd: 2.8}",
             "controller.max_tilt=0.2", "duration=15"});
    double tilt = 0.0, peak = 0.0;
    for (const Sample& s : samples) {
      tilt = std::max(tilt, std::acos(std::cos(s.euler.roll_rad) * std::cos(s.euler.pitch_rad)));
      peak = std::max(peak, s.state.p_W_m.x());
    }
    EXPECT_LT(tilt, 0.2 + 0.005);  // the attitude loop follows the limited reference
    EXPECT_GT(tilt, 0.199);        // and the limit was reached
    // The attitude's few ms of lag and the altitude loop's coupling: mm against the model.
    EXPECT_NEAR(peak, point_mass_peak(ki, 0.2, true), 0.005);
    EXPECT_NEAR(samples.back().state.p_W_m.x(), 5.0, 0.01);
  }
}

TEST(PositionLoop, ItsKeysBelongToThePositionModeAndRollAndPitchToTheAttitudeMode) {
  const auto refusal = [](const std::vector<std::string>& sets) -> std::string {
    try {
      (void)io::load_scenario(hover_source(), sets);
      return "accepted";
    } catch (const std::exception& e) {
      return e.what();
    }
  };
  EXPECT_EQ(refusal({}), "accepted");
  const auto expect_refused = [&](const std::vector<std::string>& sets, const std::string& key) {
    const std::string message = refusal(sets);
    EXPECT_NE(message.find(key + ": "), std::string::npos) << message;
  };
  expect_refused({"references.roll=0.1"}, "references.roll");
  expect_refused({"references.pitch={initial: 0, changes: [{time: 1, value: 0.1}]}"},
                 "references.pitch");
  expect_refused({"controller.horizontal=attitude", "references.x=1"}, "references.x");
  expect_refused({"controller.horizontal=attitude", "references.y=1"}, "references.y");
  expect_refused({"controller.horizontal=attitude", "controller.max_tilt=0.2"},
                 "controller.max_tilt");
  expect_refused({"controller.horizontal=attitude", "controller.position={kp: 1, ki: 0, kd: 1}"},
                 "controller.position");
  expect_refused({"controller.max_tilt=1.6"}, "controller.max_tilt");
  expect_refused({"controller.horizontal=sideways"}, "controller.horizontal");
  expect_refused({"gravity=0"}, "gravity");
}

}  // namespace
}  // namespace quadforce
