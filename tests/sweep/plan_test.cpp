// SweepPlan: the grid's order and size, the random draws, shards, and what is refused before
// any run starts.
#include <gtest/gtest.h>

#include "support/text_assertions.hpp"
#include "sweep/sweep_support.hpp"

#include <set>
#include <string>
#include <vector>

namespace {

using quadforce::io::ScenarioError;
using quadforce::sweep::Shard;
using quadforce::sweep::SweepError;
using quadforce::sweep::SweepPlan;
using quadforce::sweep_test::short_sweep;
using quadforce::testing_support::contains;
using quadforce::testing_support::error_message;
using Values = std::vector<std::string>;

TEST(SweepPlan, GridOrderFirstParamSlowest) {
  const SweepPlan plan(
      short_sweep({"vehicle.mass=1,2,3", "controller.derivative=error,measurement"}));
  EXPECT_EQ(plan.grid_size(), 6u);
  EXPECT_EQ(plan.run_count(), 6u);
  EXPECT_EQ(plan.runs(), (std::vector<std::size_t>{0, 1, 2, 3, 4, 5}));
  const std::vector<Values> expected{{"1", "error"}, {"1", "measurement"},
                                     {"2", "error"}, {"2", "measurement"},
                                     {"3", "error"}, {"3", "measurement"}};
  for (std::size_t r = 0; r < 6; ++r) EXPECT_EQ(plan.values(r), expected[r]) << r;
  EXPECT_EQ(plan.overrides(3),
            (Values{"duration=0.2", "vehicle.mass=2", "controller.derivative=measurement"}));
  const quadforce::Scenario s = plan.scenario(3);
  EXPECT_EQ(s.plant.vehicle.mass_kg, 2.0);
  EXPECT_EQ(s.gains.derivative, quadforce::DerivativeSource::kMeasurement);
  EXPECT_EQ(s.time.duration_s, 0.2);
  EXPECT_EQ(plan.base_scenario().plant.vehicle.mass_kg, 1.0);
}

TEST(SweepPlan, ThreeDimensionalGrid) {
  const SweepPlan plan(short_sweep(
      {"vehicle.mass=1:2:3", "gravity=9,10", "environment.surface.stiffness=100:10000:3:log"}));
  EXPECT_EQ(plan.run_count(), 18u);
  EXPECT_EQ(plan.values(0), (Values{"1", "9", "100"}));
  EXPECT_EQ(plan.values(1), (Values{"1", "9", "1000"}));
  EXPECT_EQ(plan.values(3), (Values{"1", "10", "100"}));
  EXPECT_EQ(plan.values(6), (Values{"1.5", "9", "100"}));
  EXPECT_EQ(plan.values(17), (Values{"2", "10", "10000"}));
}

TEST(SweepPlan, RandomParamsRepeatEachGridPoint) {
  auto d = short_sweep({"vehicle.mass=1,2", "environment.surface.stiffness=uniform:500:5000",
                        "gravity=normal:9.81:0.01"});
  d.samples = 3;
  const SweepPlan plan(d);
  EXPECT_EQ(plan.grid_size(), 2u);
  EXPECT_EQ(plan.run_count(), 6u);
  std::set<std::string> stiffness;
  for (std::size_t r = 0; r < 6; ++r) {
    const Values v = plan.values(r);
    EXPECT_EQ(v[0], r < 3 ? "1" : "2") << r;  // grid point r / samples
    stiffness.insert(v[1]);
    const double k = std::stod(v[1]);
    EXPECT_GE(k, 500.0);
    EXPECT_LT(k, 5000.0);
    EXPECT_NEAR(std::stod(v[2]), 9.81, 0.1);
    // The text is the shortest form of the drawn double: it loads back exactly.
    EXPECT_EQ(plan.scenario(r).plant.surface.stiffness_N_per_m, k);
  }
  EXPECT_EQ(stiffness.size(), 6u);  // every run has its own draw

  // The same seed gives the same draws; another seed others.
  const SweepPlan same(d);
  d.seed = 1;
  const SweepPlan other(d);
  for (std::size_t r = 0; r < 6; ++r) {
    EXPECT_EQ(same.values(r), plan.values(r));
    EXPECT_NE(other.values(r)[1], plan.values(r)[1]);
  }
  // A random param alone, --samples 1 by default.
  const SweepPlan one(short_sweep({"vehicle.mass=uniform:0.9:1.1"}));
  EXPECT_EQ(one.run_count(), 1u);
}

TEST(SweepPlan, DrawsDoNotDependOnTheShard) {
  auto d = short_sweep({"vehicle.mass=uniform:0.9:1.1"});
  d.samples = 10;
  const SweepPlan whole(d);
  d.shard = Shard{1, 3};
  const SweepPlan shard(d);
  EXPECT_EQ(shard.run_count(), 10u);
  EXPECT_EQ(shard.runs(), (std::vector<std::size_t>{1, 4, 7}));
  for (std::size_t r = 0; r < 10; ++r) EXPECT_EQ(shard.values(r), whole.values(r));
  d.shard = Shard{12, 16};  // more shards than runs: some shards are empty
  EXPECT_TRUE(SweepPlan(d).runs().empty());
}

TEST(SweepPlan, SamplesOnlyWithARandomParam) {
  auto d = short_sweep({"vehicle.mass=1,2"});
  d.samples = 2;
  const auto message = error_message<SweepError>([&] { SweepPlan plan(d); });
  ASSERT_TRUE(message);
  EXPECT_TRUE(contains(*message, "--samples 2: only with a random param"));
}

TEST(SweepPlan, UnknownKeysFailBeforeAnyRun) {
  const auto unknown =
      error_message<SweepError>([] { SweepPlan p(short_sweep({"vehicle.mas=1,2"})); });
  ASSERT_TRUE(unknown);
  EXPECT_EQ(*unknown,
            "--param vehicle.mas=1,2: vehicle.mas: unknown key 'mas'; the keys here are: "
            "arm_length, inertia, mass, rotor, tool_offset, yaw_moment_coefficient");
  const auto typo = error_message<SweepError>([] {
    SweepPlan p(short_sweep({"vehicle.mass=1", "enviroment.surface.stiffness=1:2:3"}));
  });
  ASSERT_TRUE(typo);
  EXPECT_TRUE(contains(*typo, "--param enviroment.surface.stiffness=1:2:3: "));
  EXPECT_TRUE(contains(*typo, "unknown key 'enviroment'"));
  const auto random = error_message<SweepError>(
      [] { SweepPlan p(short_sweep({"vehicle.rotor.tau=uniform:0:1"})); });
  ASSERT_TRUE(random);
  EXPECT_TRUE(contains(
      *random, "--param vehicle.rotor.tau=uniform:0:1: vehicle.rotor.tau: unknown key 'tau'"));
  const auto through_a_number =
      error_message<SweepError>([] { SweepPlan p(short_sweep({"vehicle.mass.kg=1"})); });
  ASSERT_TRUE(through_a_number);
  EXPECT_TRUE(contains(*through_a_number, "'vehicle.mass' is not a section of keys"));
  // A key of a schedule written as a mapping is a key (paper-force's references.z is one).
  EXPECT_NO_THROW(SweepPlan(short_sweep({"references.z.initial=4.9,4.95"})));
  // Bad values are not refused up front: they become rejected rows.
  EXPECT_NO_THROW(SweepPlan(short_sweep({"vehicle.mass=-1,1"})));
}

TEST(SweepPlan, OtherRefusals) {
  const auto twice = error_message<SweepError>([] {
    SweepPlan p(short_sweep({"vehicle.mass=1,2", "vehicle.mass=uniform:1:2"}));
  });
  ASSERT_TRUE(twice);
  EXPECT_TRUE(contains(*twice,
                       "--param vehicle.mass=uniform:1:2: the key vehicle.mass is already "
                       "swept by --param vehicle.mass=1,2"));
  const auto none = error_message<SweepError>([] { SweepPlan p(short_sweep({})); });
  ASSERT_TRUE(none);
  EXPECT_TRUE(contains(*none, "at least one --param"));
  const auto huge = error_message<SweepError>([] {
    SweepPlan p(short_sweep({"vehicle.mass=1:2:100000", "gravity=1:2:1000"}));
  });
  ASSERT_TRUE(huge);
  EXPECT_TRUE(contains(*huge, "more than 10000000 runs"));
  // The base scenario with its --set overrides must load.
  const auto base = error_message<ScenarioError>(
      [] { SweepPlan p(short_sweep({"vehicle.mass=1,2"}, {"duration=-1"})); });
  ASSERT_TRUE(base);
  EXPECT_TRUE(contains(*base, "--set duration=-1: duration: expected"));
}

}  // namespace
