// The Hunt-Crossley normal law (model/surface.hpp) in whole runs: its equilibrium, its lanes,
// and the keys that belong to one law or the other.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "quadforce/engine/episode_batch.hpp"
#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/kinds/contact_analysis.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "support/summaries.hpp"

namespace quadforce {
namespace {

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

/// paper-force against a Hunt-Crossley ceiling: k (N/m^n), n, alpha (s/m).
Scenario hunt_crossley(const std::string& k, const std::string& n, const std::string& alpha,
                       std::vector<std::string> sets = {}) {
  sets.insert(sets.begin(), {"environment.surface.normal_law=hunt_crossley",
                             "environment.surface.stiffness=" + k,
                             "environment.surface.hunt_crossley_exponent=" + n,
                             "environment.surface.hunt_crossley_damping=" + alpha});
  return io::load_scenario(*io::builtin_source("paper-force"), sets);
}

struct Recorder final : SampleSink {
  std::vector<Sample> samples;
  void on_sample(const Sample& s) override { samples.push_back(s); }
};

TEST(HuntCrossley, APressHeldAtRestSitsAtTheDepthWhereKDToTheNIsTheForce) {
  // The paper's task (f_d = 5 N) on a Hertz-like ceiling, k = 3e4 N/m^1.5: at rest
  // (d_dot = 0) f = k d^n, so d = (f / k)^(1/n) = 3.03 mm at 5 N.
  const Scenario s = hunt_crossley("30000", "1.5", "0.5", {"output.dt=0.01"});
  Recorder rec;
  const std::unique_ptr<Controller> c = controller_registry().make(s);
  const BatchRunResult r = Simulator(s).simulate(*c, &rec);
  EXPECT_EQ(r.summary.status, EpisodeStatus::kOk) << status_name(r.summary.status);
  const Sample& last = rec.samples.back();
  const double f = last.contact.normal_force_N;
  EXPECT_NEAR(f, 5.0, 0.05 * 5.0);  // in the force band at the end
  // The law itself at the last sample: the rate term is what the residual motion leaves.
  const double d = last.contact.penetration_m;
  const double rate = last.state.v_W_m_s[2];
  EXPECT_NEAR(f, 3.0e4 * std::pow(d, 1.5) * (1.0 + 1.5 * 0.5 * rate), 1e-12 * f);
  EXPECT_NEAR(d, std::pow(f / 3.0e4, 1.0 / 1.5), 1e-3 * d);  // at rest: |d_dot| small
}

TEST(HuntCrossley, EpisodesInLanesGiveTheirRunsBitForBit) {
  const std::vector<Scenario> scenarios = {
      hunt_crossley("30000", "1.5", "0.5", {"duration=12"}),
      hunt_crossley("8000", "1.2", "0", {"duration=12"}),
      hunt_crossley("200000", "1.5", "2", {"duration=12"}),
      hunt_crossley("1000", "1", "0", {"duration=12"})};
  std::vector<RunSummary> runs;
  for (const Scenario& s : scenarios) {
    const std::unique_ptr<Controller> c = controller_registry().make(s);
    runs.push_back(Simulator(s).simulate(*c, nullptr).summary);
  }
  EpisodeBatch batch(scenarios, BatchAction::kForceSetpoint,
                     controller_registry().compiled_law("paper"));
  std::vector<double> f_d(scenarios.size());
  for (bool running = true; running;) {
    running = false;
    for (std::size_t i = 0; i < scenarios.size(); ++i) {
      f_d[i] = batch.signals(i).measured.f_desired_N;
      running = running || batch.end(i) == EpisodeEnd::kRunning;
    }
    if (running) batch.step(f_d);
  }
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    test::expect_identical(batch.summary(i), runs[i], "episode " + std::to_string(i));
  }
  EXPECT_NE(bits(runs[0].max_penetration_m), bits(runs[1].max_penetration_m));
  // n = 1 without damping is the paper's spring, through the general branch: the same force
  // law, other bits (the ceiling branch sums g . x as x_z exactly), so compared to 1e-9.
  const Scenario linear = io::load_scenario(*io::builtin_source("paper-force"), {"duration=12"});
  const std::unique_ptr<Controller> c = controller_registry().make(linear);
  const RunSummary paper = Simulator(linear).simulate(*c, nullptr).summary;
  EXPECT_NEAR(runs[3].max_penetration_m, paper.max_penetration_m, 1e-9);
  // A batch does not mix the paper's linear ceiling with another law.
  const std::vector<Scenario> mixed = {linear, scenarios[0]};
  try {
    EpisodeBatch refused(mixed, BatchAction::kForceSetpoint, controller_registry().compiled_law("paper"));
    ADD_FAILURE() << "a batch mixed the laws";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("environment.surface"), std::string::npos) << e.what();
  }
}

TEST(HuntCrossley, EachLawsKeysAreRefusedUnderTheOther) {
  const auto refusal = [](const std::vector<std::string>& sets) -> std::string {
    try {
      (void)io::load_scenario(*io::builtin_source("paper-force"), sets);
      return "accepted";
    } catch (const std::exception& e) {
      return e.what();
    }
  };
  EXPECT_EQ(refusal({"environment.surface.normal_law=hunt_crossley"}), "accepted");
  const std::string damping =
      refusal({"environment.surface.normal_law=hunt_crossley", "environment.surface.damping=5"});
  EXPECT_NE(damping.find("environment.surface.damping: used by environment.surface.normal_law "
                         "linear only"), std::string::npos) << damping;
  const std::string exponent = refusal({"environment.surface.hunt_crossley_exponent=2"});
  EXPECT_NE(exponent.find("environment.surface.hunt_crossley_exponent: used by "
                          "environment.surface.normal_law hunt_crossley only"), std::string::npos)
      << exponent;
  // The contact analysis linearises the linear law only, and says so.
  try {
    (void)analyze_contact(hunt_crossley("30000", "1.5", "0.5"));
    ADD_FAILURE() << "analysed a Hunt-Crossley contact";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("environment.surface.normal_law: ", 0), 0u) << e.what();
  }
  const std::string law = refusal({"environment.surface.normal_law=hertz"});
  EXPECT_NE(law.find("environment.surface.normal_law"), std::string::npos) << law;
  EXPECT_NE(law.find("hunt_crossley"), std::string::npos) << law;  // names the choices
}

}  // namespace
}  // namespace quadforce
