// Further planes (environment.planes): a ground the vehicle rests on at the depth m g / k, its
// lanes against the lone runs, and the list's keys in files, --set and scenario.yaml.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "quadforce/engine/episode_batch.hpp"
#include "quadforce/io/scenario_yaml.hpp"

namespace quadforce {
namespace {

/// Resting on a ground plane at z = 0 (touched at the centre of gravity), rotors off; the
/// paper's ceiling far above.
io::ScenarioSource ground_source() {
  return {"planes test", R"(
name: planes
duration: 5.0
physics_dt: 0.001
control_dt: 0.001
vehicle: {mass: 1.0, arm_length: 0.25, inertia: [0.0128, 0.0128, 0.0232], yaw_moment_coefficient: 0.0383}
environment:
  planes:
    - {normal: [0.0, 0.0, 1.0], distance: 0.0, stiffness: 10000.0, damping: 200.0}
references:
  z: 0.0
initial:
  position: [0.0, 0.0, 0.0]
)", "planes"};
}

/// z(t) of episodes with every rotor at thrust_N / 4.
std::vector<std::vector<double>> heights(const std::vector<Scenario>& scenarios, double thrust_N) {
  EpisodeBatch batch(scenarios, BatchAction::kRotorThrusts);
  std::vector<std::vector<double>> z(scenarios.size());
  const std::vector<double> actions(4 * scenarios.size(), thrust_N / 4.0);
  for (bool running = true; running;) {
    running = false;
    for (std::size_t i = 0; i < scenarios.size(); ++i) {
      const EpisodeSignals& s = batch.signals(i);
      z[i].push_back(s.truth().p_W_m[2]);
      running = running || s.end == EpisodeEnd::kRunning;
    }
    if (running) batch.step(actions);
  }
  return z;
}

TEST(Planes, AVehicleAtRestOnTheGroundSitsAtTheDepthWhereKDIsItsWeight) {
  const Scenario s = io::load_scenario(ground_source());
  const std::vector<double> z = heights({s}, 0.0)[0];
  // m g = k d: d = 9.81 / 10000 = 0.981 mm, reached without bouncing off (c = 200 N s/m damps
  // the 100 rad/s mode critically), and held.
  const double d = 1.0 * 9.81 / 10000.0;
  EXPECT_NEAR(z.back(), -d, 1e-9);
  double lowest = 0.0;
  for (const double h : z) lowest = std::min(lowest, h);
  EXPECT_GT(lowest, -d * (1.0 + 1e-6));  // no overshoot below the rest depth
  // Half its weight in thrust: deeper by half as much less.
  const std::vector<double> half = heights({s}, 0.5 * 9.81)[0];
  EXPECT_NEAR(half.back(), -0.5 * d, 1e-9);
}

TEST(Planes, TheGroundInLanesAsAlone) {
  // Four grounds of different stiffness under a thrust of 2 N; the last with a wall at
  // x = 0.5 m that the vehicle slides into (no friction) and bounces off.
  const double stiffness[] = {10000.0, 20000.0, 5000.0, 40000.0};
  std::vector<Scenario> scenarios;
  for (const double k : stiffness) {
    std::vector<std::string> sets{"environment.planes[0].stiffness=" + std::to_string(k)};
    if (k == 40000.0) {
      sets.push_back("environment.planes[1]={normal: [-1, 0, 0], distance: 0.5, stiffness: 1000}");
      sets.push_back("initial.velocity=[1, 0, 0]");
    }
    scenarios.push_back(io::load_scenario(ground_source(), sets));
  }
  const std::vector<std::vector<double>> lanes = heights(scenarios, 2.0);
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    const std::vector<double> alone = heights({scenarios[i]}, 2.0)[0];
    ASSERT_EQ(alone.size(), lanes[i].size());
    for (std::size_t k = 0; k < alone.size(); ++k) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(alone[k]), std::bit_cast<std::uint64_t>(lanes[i][k]))
          << "lane " << i << ", tick " << k;
    }
    EXPECT_NEAR(lanes[i].back(), -(9.81 - 2.0) / stiffness[i], 1e-9) << "lane " << i;
  }
}

TEST(Planes, TheListReadsWritesAndRefusesByItem) {
  const auto refusal = [](const std::vector<std::string>& sets) -> std::string {
    try {
      (void)io::load_scenario(ground_source(), sets);
      return "accepted";
    } catch (const std::exception& e) {
      return e.what();
    }
  };
  const auto expect_refused = [&](const std::vector<std::string>& sets, const std::string& text) {
    const std::string message = refusal(sets);
    EXPECT_NE(message.find(text), std::string::npos) << message;
  };
  expect_refused({"environment.planes[0].stiffnes=1"},
                 "environment.planes[0].stiffnes: unknown key 'stiffnes'");
  expect_refused({"environment.planes[0].stiffness=-1"}, "environment.planes[0].stiffness");
  expect_refused({"environment.planes[2].stiffness=1"}, "has 1 items");
  expect_refused({"environment.planes=[{}, {}, {}, {}]"}, "environment.planes: expected at most 3 items");
  expect_refused({"environment.planes=[1]"}, "environment.planes[0]: expected a mapping");
  expect_refused({"environment.planes[0].friction.kinetic=0.5"},
                 "environment.planes[0].friction.kinetic: expected at most friction.static");
  expect_refused({"environment.surface.touches=tool"}, "environment.surface.touches");

  // An item's defaults are a ground's; --set appends the next item.
  const Scenario s = io::load_scenario(
      ground_source(), {"environment.planes[1].stiffness=500", "environment.planes[1].touches=tool"});
  ASSERT_EQ(s.plant.planes.size(), 2u);
  EXPECT_EQ(s.plant.planes[1].normal_W, Vec3(0.0, 0.0, 1.0));
  EXPECT_EQ(s.plant.planes[1].distance_m(), 0.0);
  EXPECT_EQ(s.plant.planes[1].stiffness_N_per_m, 500.0);
  EXPECT_TRUE(s.plant.planes[1].touches_tool);
  EXPECT_FALSE(s.plant.planes[0].touches_tool);
  // scenario.yaml's text reads back to the same planes.
  const Scenario back = io::load_scenario({"written", io::scenario_to_yaml(s), "planes"});
  ASSERT_EQ(back.plant.planes.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.plant.planes[i].normal_W, s.plant.planes[i].normal_W);
    EXPECT_EQ(back.plant.planes[i].point_W_m, s.plant.planes[i].point_W_m);
    EXPECT_EQ(back.plant.planes[i].stiffness_N_per_m, s.plant.planes[i].stiffness_N_per_m);
    EXPECT_EQ(back.plant.planes[i].damping_N_s_per_m, s.plant.planes[i].damping_N_s_per_m);
    EXPECT_EQ(back.plant.planes[i].touches_tool, s.plant.planes[i].touches_tool);
  }
  // Without planes scenario.yaml has no planes key.
  const Scenario none = io::load_scenario(ground_source(), {"environment.planes=[]"});
  EXPECT_TRUE(none.plant.planes.empty());
  EXPECT_EQ(io::scenario_to_yaml(none).find("planes:"), std::string::npos);
}

}  // namespace
}  // namespace quadforce
