// The built-in wall-press: the geometric controller hovering beside a vertical wall presses it
// with 5 N through a tool 0.3 m ahead, gravity along the wall, held by friction.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "support/summaries.hpp"

namespace quadforce {
namespace {

struct Recorder final : SampleSink {
  std::vector<Sample> samples;
  void on_sample(const Sample& s) override { samples.push_back(s); }
};

TEST(WallPress, SettlesAtFiveNewtonsWithTheToolHeldOnTheWall) {
  const Scenario s = io::load_scenario(*io::builtin_source("wall-press"));
  ASSERT_EQ(s.controller_kind, "geometric");
  const std::unique_ptr<Controller> c = controller_registry().make(s);
  Recorder rec;
  const RunSummary r = Simulator(s).run(*c, &rec);
  std::printf("wall-press: status %s, contact %.3f s, settled %.3f s, final %.4f N, peak %.3f N, "
              "max tilt %.3f rad\n",
              status_name(r.status), r.contact_time_s.value_or(-1.0),
              r.force_settling_time_from_start_s.value_or(-1.0), r.final_force_N.value_or(-1.0),
              r.peak_force_N, r.max_tilt_rad);
  EXPECT_EQ(r.status, EpisodeStatus::kOk);
  ASSERT_TRUE(r.force_settling_time_from_start_s.has_value());
  // In the metrics' band (5 %) to the end, and the integral admittance leaves no error: within
  // 1 % over the last second.
  EXPECT_NEAR(r.final_force_N.value_or(0.0), 5.0, 0.01 * 5.0);

  // The tool's displacement along the wall while in contact: its point p + R r_B, the normal
  // part removed, from where it first touched.
  const Vec3 n = s.plant.surface.normal_W;
  const Vec3 r_B = s.plant.vehicle.tool_offset_B_m;
  std::optional<Vec3> first;
  double drift = 0.0;
  for (const Sample& x : rec.samples) {
    if (!(x.contact.normal_force_N > 0.0)) continue;
    const Vec3 tool = x.state.p_W_m + x.state.q_WB.toRotationMatrix() * r_B;
    const Vec3 along = tool - n * n.dot(tool);
    if (!first) first = along;
    drift = std::max(drift, (along - *first).norm());
  }
  ASSERT_TRUE(first.has_value());
  std::printf("wall-press: tool drift along the wall %.3g m\n", drift);
  EXPECT_LT(drift, 0.01);
  // The run's own metric, over every tick (the samples are every tick here: the same).
  ASSERT_TRUE(r.tool_lateral_drift_m.has_value());
  EXPECT_NEAR(*r.tool_lateral_drift_m, drift, 1e-12);
  // The wall pushes the vehicle back along its normal n = (-1, 0, 0) with the 5 N.
  const Sample& last = rec.samples.back();
  EXPECT_NEAR(-last.contact.force_W_N.x(), 5.0, 0.05 * 5.0);
  EXPECT_EQ(last.contact.planes_force_W_N.z(), 0.0);  // off the ground
}

TEST(WallPress, FourLanesOnTheWallEqualTheirLoneRunsBitForBit) {
  // The lanes implement the contact of a tool at the centre of gravity (Simulator::batches_with):
  // the wall, its friction and the ground with the tool at the centre, pushing 3 to 6 N.
  std::vector<Scenario> scenarios;
  for (const char* f : {"3", "4", "5", "6"}) {
    scenarios.push_back(io::load_scenario(
        *io::builtin_source("wall-press"),
        {"duration=10", "vehicle.tool_offset=[0, 0, 0]", std::string("references.force=") + f}));
  }
  std::vector<Simulator> sims(scenarios.begin(), scenarios.end());
  std::vector<const Simulator*> pointers;
  for (const Simulator& x : sims) pointers.push_back(&x);
  ASSERT_TRUE(controller_registry().share_lanes(sims[0], sims[3]));
  const CompiledLaw& law = *controller_registry().compiled_law("geometric");
  const std::vector<BatchRunResult> lanes = law.simulate_lanes(pointers);
  ASSERT_EQ(lanes.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const BatchRunResult alone = law.simulate(sims[i], nullptr);
    const std::unique_ptr<Controller> c = controller_registry().make(scenarios[i]);
    test::expect_identical(lanes[i].summary, alone.summary, "lane " + std::to_string(i));
    test::expect_identical(sims[i].simulate(*c, nullptr).summary, alone.summary,
                           "virtual " + std::to_string(i));
    EXPECT_TRUE(alone.summary.contact_time_s.has_value());
  }
}

}  // namespace
}  // namespace quadforce
