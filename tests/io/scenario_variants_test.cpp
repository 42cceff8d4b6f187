// ScenarioVariants: one text parsed once, many loads with their own overrides (a sweep's runs).
// Every load must give what load_scenario gives for the same text and overrides: the same
// scenario, or the same error message, line numbers of the file included.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "support/scenario_texts.hpp"
#include "support/text_assertions.hpp"

namespace {

using quadforce::Scenario;
using quadforce::io::load_scenario;
using quadforce::io::scenario_to_yaml;
using quadforce::io::ScenarioError;
using quadforce::io::ScenarioSource;
using quadforce::io::ScenarioVariants;
using quadforce::testing_support::error_message;
using quadforce::testing_support::starts_with;
using Overrides = std::vector<std::string>;

// No vehicle, envelope or force_control section: overrides must create them.
const std::string& kBase = quadforce::testing_support::kOverrideBase;

/// What loading gives: the resolved scenario as text, or the error message.
struct Outcome {
  std::optional<std::string> scenario_yaml;
  std::optional<std::string> error;
};

template <typename Load>
Outcome outcome_of(Load&& load) {
  Outcome o;
  o.error = error_message<ScenarioError>([&] { o.scenario_yaml = scenario_to_yaml(load()); });
  return o;
}

/// Checks ScenarioVariants(source, base).load(more) against load_scenario(source, base + more).
void expect_same_as_load_scenario(const ScenarioSource& source, const Overrides& base,
                                  const Overrides& more) {
  Overrides all = base;
  all.insert(all.end(), more.begin(), more.end());
  const Outcome expected = outcome_of([&] { return load_scenario(source, all); });
  const ScenarioVariants variants(source, base);
  const Outcome got = outcome_of([&] { return variants.load(more); });
  EXPECT_EQ(got.error, expected.error) << source.origin << " with " << ::testing::PrintToString(all);
  EXPECT_EQ(got.scenario_yaml, expected.scenario_yaml)
      << source.origin << " with " << ::testing::PrintToString(all);
}

// Overrides of every kind that scenario_overrides_test.cpp checks one by one: numbers, lists,
// mappings, null, new sections, and each kind of rejection.
const std::vector<Overrides> kRunOverrides{
    {},
    {"duration=2.5", "vehicle.mass=1.5", "environment.surface.distance=7"},
    {"duration=2", "duration=3"},
    {"vehicle.inertia=[0.02, 0.02, 0.04]"},
    {"references.z={initial: 1, changes: [{time: 0.5, value: 2, ramp: 0.2}]}"},
    {"vehicle.rotor.thrust_max=null"},
    {"gravity="},
    {"force_control.correction_limits.max=0.02", "force_control.mode=force"},
    {"vehicle.mas=2"},
    {"foo.bar=1"},
    {"duration"},
    {"vehicle..mass=1"},
    {"vehicle.inertia=[0.01,0.01"},
    {"vehicle.mass=-1"},
    {"control_dt=0.0015"},
    {"duration=long"},
    {"vehicle={mass: 2, arm_length: -1}"},
    {"physics_dt=0.0007"},
    {"initial.attitude=[0.3, 0, 0]", "envelope.max_tilt=0.2"},
    {"vehicle.inertia=[0.01,-1,0.02]"},
    {"references.z={initial: 1}", "references.z.changes=[{time: 0.5, value: 2, ramp: -1}]"},
    {"duration.x=1"},
    {"initial.position.x=1"},
};

TEST(ScenarioVariants, EveryLoadIsThatOfLoadScenario) {
  const ScenarioSource base{"base.yaml", kBase, "base"};
  const std::optional<ScenarioSource> builtin = quadforce::io::builtin_source("paper-force");
  ASSERT_TRUE(builtin.has_value());
  for (const Overrides& more : kRunOverrides) {
    expect_same_as_load_scenario(base, {}, more);
    expect_same_as_load_scenario(base, {"duration=4", "vehicle.mass=1.2"}, more);
    expect_same_as_load_scenario(*builtin, {}, more);
    expect_same_as_load_scenario(*builtin, {"environment.surface.stiffness=2000"}, more);
  }
}

TEST(ScenarioVariants, LaterOverridesWin) {
  const ScenarioVariants variants({"base.yaml", kBase, "base"}, {"duration=2"});
  EXPECT_EQ(variants.load({}).time.duration_s, 2.0);
  EXPECT_EQ(variants.load({"duration=3"}).time.duration_s, 3.0);
  // A load leaves the parsed tree as it was.
  EXPECT_EQ(variants.load({}).time.duration_s, 2.0);
}

TEST(ScenarioVariants, AnErrorInTheFileStillNamesItsLine) {
  // The parsed copy has no line numbers; the message must have them all the same.
  const ScenarioSource bad{"base.yaml", kBase + "vehicle:\n  mass: -2\n", "base"};  // line 9
  const ScenarioVariants variants(bad, {});
  const std::optional<std::string> m =
      error_message<ScenarioError>([&] { variants.load({"vehicle.arm_length=0.3"}); });
  ASSERT_TRUE(m.has_value());
  EXPECT_TRUE(starts_with(*m, "base.yaml:9: vehicle.mass: "));
}

TEST(ScenarioVariants, ConstructionRejectsWhatCannotParse) {
  const std::optional<std::string> yaml = error_message<ScenarioError>(
      [] { ScenarioVariants({"bad.yaml", "duration: [1\n", "bad"}, {}); });
  ASSERT_TRUE(yaml.has_value());
  EXPECT_TRUE(starts_with(*yaml, "bad.yaml:")) << *yaml;
  const std::optional<std::string> override = error_message<ScenarioError>(
      [] { ScenarioVariants({"base.yaml", kBase, "base"}, {"duration.x=1"}); });
  ASSERT_TRUE(override.has_value());
  EXPECT_TRUE(starts_with(*override, "--set duration.x=1: 'duration' is not a section of keys"));
}

TEST(ScenarioVariants, LoadsFromSeveralThreadsAtOnce) {
  const std::optional<ScenarioSource> builtin = quadforce::io::builtin_source("paper-force");
  ASSERT_TRUE(builtin.has_value());
  const ScenarioVariants variants(*builtin, {});
  constexpr std::size_t kThreads = 2;
  constexpr std::size_t kPerThread = 40;
  const auto value = [](std::size_t t, std::size_t i) { return double(1000 + 100 * t + i); };
  std::vector<std::vector<double>> stiffness(kThreads);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (std::size_t i = 0; i < kPerThread; ++i) {
        const std::string set = fmt::format("environment.surface.stiffness={}", value(t, i));
        stiffness[t].push_back(variants.load({set}).plant.surface.stiffness_N_per_m);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (std::size_t t = 0; t < kThreads; ++t) {
    ASSERT_EQ(stiffness[t].size(), kPerThread);
    for (std::size_t i = 0; i < kPerThread; ++i) EXPECT_EQ(stiffness[t][i], value(t, i));
  }
}

}  // namespace
