// The built-in take-off-and-land: from rest on a ground plane to the paper's 5 N press on the
// ceiling, and back to rest on the ground with the rotors at their minimum thrust.
#include <gtest/gtest.h>

#include <vector>

#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/kinds/paper_controller_params.hpp"

namespace quadforce {
namespace {

struct Recorder final : SampleSink {
  std::vector<Sample> samples;
  void on_sample(const Sample& s) override { samples.push_back(s); }
};

TEST(TakeOffAndLand, RestsOnTheGroundPressesTheCeilingAndRestsAgain) {
  const Scenario s = io::load_scenario(*io::builtin_source("take-off-and-land"));
  PaperController c(paper_controller_params(s));
  Recorder rec;
  const RunSummary r = Simulator(s).run(c, &rec);
  EXPECT_EQ(r.status, EpisodeStatus::kOk);
  // At rest on the 10000 N/m ground: m g = k d, d = 0.981 mm, before and after.
  const double rest_z = -1.0 * 9.81 / 10000.0;
  const Sample& first = rec.samples.front();
  EXPECT_NEAR(first.state.p_W_m.z(), rest_z, 1e-12);
  EXPECT_NEAR(first.contact.planes_force_W_N.z(), 9.81, 1e-9);  // the ground bears its weight
  const Sample& last = rec.samples.back();
  EXPECT_NEAR(last.state.p_W_m.z(), rest_z, 1e-9);
  EXPECT_NEAR(last.contact.planes_force_W_N.z(), 9.81, 1e-6);
  for (int j = 0; j < 4; ++j) EXPECT_EQ(last.state.rotor_thrust_N[j], 0.0);  // rotors stopped
  EXPECT_LT(std::abs(last.state.p_W_m.x()) + std::abs(last.state.p_W_m.y()), 1e-12);
  // In between, the paper's press: in the 5 % band of 5 N before it lets go at 60 s.
  const Sample& pressing = rec.samples[static_cast<std::size_t>(59.9 / 0.001)];
  EXPECT_NEAR(pressing.contact.normal_force_N, 5.0, 0.05 * 5.0);
  EXPECT_EQ(pressing.contact.planes_force_W_N.z(), 0.0);  // off the ground
}

}  // namespace
}  // namespace quadforce
