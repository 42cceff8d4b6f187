// The built-in press-offset-tool: the paper's 5 N press with the tool 5 cm ahead of and 10 cm
// above the centre of gravity, held in place by friction (mu 0.5) and the position loop; and
// what each part does: without friction the position loop's proportional term leaves the
// offset that holds the contact moment, which the drift metric reports (status drifted), and
// the contact moment's compensation removes it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/kinds/paper_controller_params.hpp"

namespace quadforce {
namespace {

RunSummary run(const std::vector<std::string>& overrides = {}) {
  const Scenario s = io::load_scenario(*io::builtin_source("press-offset-tool"), overrides);
  PaperController c(paper_controller_params(s));
  return Simulator(s).run(c, nullptr);
}

const char* const kFrictionOff = "environment.surface.friction={static: 0, kinetic: 0}";

TEST(PressOffsetTool, HoldsTheToolInPlaceAndSettlesTheForce) {
  const RunSummary r = run();
  EXPECT_EQ(r.status, EpisodeStatus::kOk);
  ASSERT_TRUE(r.tool_lateral_drift_m);
  EXPECT_LT(*r.tool_lateral_drift_m, 0.01);
  EXPECT_LT(*r.tool_lateral_drift_m, 1e-4);  // measured 34 um: the friction's presliding
  EXPECT_EQ(r.slip_time_s, 0.0);
  EXPECT_TRUE(r.force_settling_time_from_start_s);
  ASSERT_TRUE(r.final_force_N);
  EXPECT_NEAR(*r.final_force_N, 5.0, 0.05 * 5.0);
  // It took off from the ground, which bore its weight: m g = 9.81 N, 0.981 mm deep.
  ASSERT_TRUE(r.plane_peak_force_N[0]);
  EXPECT_NEAR(*r.plane_peak_force_N[0], 9.81, 1e-9);
}

TEST(PressOffsetTool, WithoutFrictionThePositionLoopsOffsetIsReportedAsDrift) {
  // The contact moment r_x f = 0.05 m x 5 N is held by the pitch PID (kp 10 N m/rad, no
  // integral) with an error of r_x f / kp = 0.025 rad; level in the end (nothing else pushes
  // sideways), the reference is then tilted by it, which the position loop (kp 4 s^-2, no
  // integral) asks for with an error e = g tan(0.025) / 4 = 61.3 mm. Within 5 %: the force is
  // within its 5 % band.
  const RunSummary r = run({kFrictionOff});
  EXPECT_EQ(r.status, EpisodeStatus::kDrifted);
  ASSERT_TRUE(r.tool_lateral_drift_m);
  const double expected = 9.81 * std::tan(0.05 * 5.0 / 10.0) / 4.0;
  EXPECT_NEAR(*r.tool_lateral_drift_m, expected, 0.05 * expected);
  EXPECT_GT(r.slip_time_s, 1.0);
  // The force still settles: only the drift tells.
  EXPECT_TRUE(r.force_settling_time_from_start_s);
}

TEST(PressOffsetTool, TheContactMomentsCompensationHoldsItWithoutFriction) {
  const RunSummary r = run({kFrictionOff, "controller.contact_moment=compensate"});
  EXPECT_EQ(r.status, EpisodeStatus::kOk);
  ASSERT_TRUE(r.tool_lateral_drift_m);
  EXPECT_LT(*r.tool_lateral_drift_m, 1e-3);  // measured 4.6 um
  EXPECT_LT(r.max_tilt_rad, 0.01);
}

}  // namespace
}  // namespace quadforce
