// A registered controller kind's own parameters (controller.params, issue 26) through every
// layer that takes scenario keys: the reader (refusals at file:line or --set, with the key and
// what was expected), the writer, `quadforce schema`, --set (what Python's quadforce.load(set=)
// passes on), sweeps and tune, and the factory that reads them.
//
// The kinds are registered in the process-global registry under names no other suite uses; this
// suite is a binary of its own so that the io suite's docs test sees the built-in kinds only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "quadforce/io/scenario_schema.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/kinds/scenario_check.hpp"
#include "quadforce/sweep/sweep.hpp"
#include "quadforce/tune/tune.hpp"
#include "support/text_assertions.hpp"

namespace {

using namespace quadforce;
using testing_support::contains;
using testing_support::error_message;

constexpr const char* kLift = "kind_params_test_lift";
constexpr const char* kOther = "kind_params_test_other";

/// Each rotor thrust_scale m g / 4: at scale 1 a vehicle at rest hovers, below it falls, above
/// it climbs with (scale - 1) g. The gravity and mass are the scenario's.
class ScaledHover final : public Controller {
 public:
  explicit ScaledHover(const Scenario& s)
      : thrust_N_(s.controller_params.at("thrust_scale") * s.plant.vehicle.mass_kg *
                  s.plant.gravity_m_s2 / 4.0) {}
  void reset() noexcept override {}
  void update(const ControllerInput&, double, ControllerOutput& out) noexcept override {
    for (double& f : out.rotor_thrust_N) f = thrust_N_;
  }

 private:
  double thrust_N_;
};

/// Registers the test kinds once per process (every TEST may be the first).
void register_test_kinds() {
  static const bool registered = [] {
    register_controller(
        kLift, "m g / 4 on each rotor times thrust_scale (kind_params_test.cpp)",
        {{.name = "thrust_scale",
          .unit = "1",
          .default_value = 1.0,
          .min = 0.5,
          .max = 1.5,
          .meaning = "the rotors' thrust as a fraction of the hover thrust m g"},
         {.name = "settle_time",
          .unit = "s",
          .default_value = 0.25,
          .min = 0.0,
          .min_open = true,
          .meaning = "unused; a second parameter with an open bound"}},
        [](const Scenario& s) { return std::make_unique<ScaledHover>(s); });
    register_controller(kOther, "another kind with a parameter of its own",
                        {{.name = "other_gain",
                          .unit = "N",
                          .default_value = 2.0,
                          .min = 0.0,
                          .max = 10.0,
                          .meaning = "unused"}},
                        [](const Scenario& s) { return std::make_unique<ScaledHover>(s); });
    return true;
  }();
  (void)registered;
}

class KindParams : public ::testing::Test {
 protected:
  void SetUp() override { register_test_kinds(); }
};

/// A scenario file: 1 s at rest at 1 m (the default ceiling is at 5 m), the lift kind, and
/// `params` (lines from line 10 on) under controller.params.
io::ScenarioSource file_with(const std::string& params, const std::string& kind = kLift) {
  return io::ScenarioSource{"lift.yaml",
                            "duration: 1\n"                   // 1
                            "physics_dt: 0.001\n"             // 2
                            "control_dt: 0.001\n"             // 3
                            "references:\n"                   // 4
                            "  z: 1\n"                        // 5
                            "initial:\n"                      // 6
                            "  position: [0, 0, 1]\n"         // 7
                            "controller:\n"                   // 8
                            "  kind: " + kind + "\n" +        // 9
                                (params.empty() ? "" : "  params:\n" + params),  // 10, 11...
                            "lift"};
}

std::string load_error(const io::ScenarioSource& source,
                       const std::vector<std::string>& sets = {}) {
  const std::optional<std::string> m =
      error_message<io::ScenarioError>([&] { (void)io::load_scenario(source, sets); });
  return m.value_or("(loaded)");
}

TEST_F(KindParams, AreReadFromTheFileAndAnAbsentOneTakesItsDefault) {
  const Scenario s = io::load_scenario(file_with("    thrust_scale: 1.25\n"));
  EXPECT_EQ(s.controller_kind, kLift);
  EXPECT_EQ(s.controller_params.at("thrust_scale"), 1.25);
  EXPECT_EQ(s.controller_params.at("settle_time"), 0.25);  // absent: the declared default
  EXPECT_EQ(s.controller_params.values().size(), 2U);

  const Scenario defaults = io::load_scenario(file_with(""));
  EXPECT_EQ(defaults.controller_params, defaults_of(controller_registry().params(kLift)));
}

TEST_F(KindParams, OutOfRangeIsRefusedAtFileLineAndKeyWithTheRange) {
  EXPECT_EQ(load_error(file_with("    thrust_scale: 3\n")),
            "lift.yaml:11: controller.params.thrust_scale: expected a number in [0.5, 1.5] (1), "
            "got 3");
  EXPECT_EQ(load_error(file_with("    thrust_scale: 0.4999\n")),
            "lift.yaml:11: controller.params.thrust_scale: expected a number in [0.5, 1.5] (1), "
            "got 0.4999");
  // The ends of a closed range are accepted; an open end is not.
  EXPECT_EQ(io::load_scenario(file_with("    thrust_scale: 1.5\n")).controller_params.at(
                "thrust_scale"),
            1.5);
  EXPECT_EQ(load_error(file_with("    thrust_scale: 1\n    settle_time: 0\n")),
            "lift.yaml:12: controller.params.settle_time: expected a number > 0 (s), got 0");
}

TEST_F(KindParams, NonNumbersAreRefusedAsEveryKeysAre) {
  EXPECT_EQ(load_error(file_with("    thrust_scale: fast\n")),
            "lift.yaml:11: controller.params.thrust_scale: expected a number in [0.5, 1.5] (1), "
            "got 'fast'");
  EXPECT_EQ(load_error(file_with("    thrust_scale: [1]\n")),
            "lift.yaml:11: controller.params.thrust_scale: expected a number in [0.5, 1.5] (1), "
            "got a list");
  EXPECT_EQ(load_error(file_with("    thrust_scale: null\n")),
            "lift.yaml:11: controller.params.thrust_scale: expected a number in [0.5, 1.5] (1), "
            "got null");
  EXPECT_EQ(load_error(file_with("    thrust_scale: .nan\n")),
            "lift.yaml:11: controller.params.thrust_scale: expected a number in [0.5, 1.5] (1), "
            "got .nan");
  EXPECT_TRUE(contains(load_error(file_with("    - 1\n")),
                       "lift.yaml:11: controller.params: expected a mapping of keys, got a list"));
}

TEST_F(KindParams, UnknownDuplicateAndOtherKindsKeysAreRefused) {
  EXPECT_EQ(load_error(file_with("    thrust_scale: 1\n    thrust: 2\n")),
            "lift.yaml:12: controller.params.thrust: unknown key 'thrust'; the parameters of "
            "controller kind 'kind_params_test_lift' are: thrust_scale, settle_time");
  EXPECT_EQ(load_error(file_with("    thrust_scale: 1\n    thrust_scale: 1.1\n")),
            "lift.yaml:12: controller.params.thrust_scale: duplicate key");
  // A key of another registered kind is named as such, not silently ignored.
  EXPECT_EQ(load_error(file_with("    other_gain: 1\n")),
            "lift.yaml:11: controller.params.other_gain: 'other_gain' is a parameter of "
            "controller kind kind_params_test_other, not of controller.kind "
            "'kind_params_test_lift', whose parameters are: thrust_scale, settle_time");
  EXPECT_EQ(load_error(file_with("    thrust_scale: 1\n", "paper")),
            "lift.yaml:11: controller.params.thrust_scale: 'thrust_scale' is a parameter of "
            "controller kind kind_params_test_lift, not of controller.kind 'paper', whose "
            "parameters are: none");
  // The kind changed by --set: the file's keys are judged against the kind the run has.
  EXPECT_EQ(load_error(file_with("    thrust_scale: 1\n"),
                       {"controller.kind=" + std::string(kOther)}),
            "lift.yaml:11: controller.params.thrust_scale: 'thrust_scale' is a parameter of "
            "controller kind kind_params_test_lift, not of controller.kind "
            "'kind_params_test_other', whose parameters are: other_gain");
}

TEST_F(KindParams, OneWrittenBesideTheKindIsRefusedWithWhereItGoes) {
  io::ScenarioSource flat = file_with("");
  flat.text += "  thrust_scale: 1.2\n";  // line 10: controller.thrust_scale
  EXPECT_EQ(load_error(flat),
            "lift.yaml:10: controller.thrust_scale: unknown key 'thrust_scale'; it is a "
            "parameter of controller kind kind_params_test_lift, written under "
            "controller.params (controller.params.thrust_scale); the keys here are: altitude, "
            "contact_moment, derivative, horizontal, kind, max_tilt, params, pitch, position, "
            "roll, yaw");
  // An unknown key before it is reported first, as unknown keys are.
  io::ScenarioSource both = file_with("");
  both.text += "  gain: 2\n  thrust_scale: 1.2\n";
  EXPECT_EQ(load_error(both),
            "lift.yaml:10: controller.gain: unknown key 'gain'; the keys here are: altitude, "
            "contact_moment, derivative, horizontal, kind, max_tilt, params, pitch, position, "
            "roll, yaw");
}

TEST_F(KindParams, SetReachesThemAndItsRefusalsNameTheSet) {
  // What the CLI's --set and Python's quadforce.load(set={...}) pass to the reader.
  const io::ScenarioSource source = file_with("");
  const Scenario s = io::load_scenario(source, {"controller.params.thrust_scale=0.75"});
  EXPECT_EQ(s.controller_params.at("thrust_scale"), 0.75);
  EXPECT_EQ(load_error(source, {"controller.params.thrust_scale=2"}),
            "--set controller.params.thrust_scale=2: controller.params.thrust_scale: expected a "
            "number in [0.5, 1.5] (1), got 2");
  EXPECT_EQ(load_error(source, {"controller.params.thrust_scale=abc"}),
            "--set controller.params.thrust_scale=abc: controller.params.thrust_scale: expected "
            "a number in [0.5, 1.5] (1), got 'abc'");
  EXPECT_EQ(load_error(source, {"controller.params.nope=1"}),
            "--set controller.params.nope=1: controller.params.nope: unknown key 'nope'; the "
            "parameters of controller kind 'kind_params_test_lift' are: thrust_scale, "
            "settle_time");
}

TEST_F(KindParams, TheWrittenScenarioHoldsThemAndReadsBackTheSame) {
  const Scenario s = io::load_scenario(file_with("    settle_time: 2\n    thrust_scale: 0.5\n"));
  const std::string yaml = io::scenario_to_yaml(s);
  // In the order the kind declares them, each with its unit.
  EXPECT_TRUE(contains(yaml, "  params:\n    thrust_scale: 0.5  # 1\n    settle_time: 2  # s\n"))
      << yaml;
  const Scenario again = io::load_scenario(io::ScenarioSource{"again.yaml", yaml, "again"});
  EXPECT_EQ(again.controller_params, s.controller_params);
  EXPECT_EQ(io::scenario_to_yaml(again), yaml);
  // The paper kind has none: its text has no controller.params at all.
  Scenario paper = s;
  paper.controller_kind = "paper";
  paper.controller_params = ControllerParamValues{};
  EXPECT_EQ(io::scenario_to_yaml(paper).find("params:"), std::string::npos);
}

TEST_F(KindParams, SchemaPrintsThemUnderTheirKindWithUnitDefaultRangeAndMeaning) {
  const std::string text = io::schema_text();
  EXPECT_TRUE(contains(
      text,
      "  kind kind_params_test_lift: m g / 4 on each rotor times thrust_scale "
      "(kind_params_test.cpp)\n"
      "    controller.params.thrust_scale\n"
      "      type: number; unit: 1; default: 1; accepted: [0.5, 1.5]\n"
      "      the rotors' thrust as a fraction of the hover thrust m g\n"
      "    controller.params.settle_time\n"
      "      type: number; unit: s; default: 0.25; accepted: > 0\n"
      "      unused; a second parameter with an open bound\n"));
  EXPECT_TRUE(contains(text, "  kind paper: the paper's controller (eq. 3-13)"));
  EXPECT_TRUE(contains(text, "runs in SIMD lanes\n    no parameters\n"));
  const std::string markdown = io::schema_markdown_block("controller");
  EXPECT_TRUE(contains(markdown,
                       "| `controller.params.thrust_scale` | number | 1 | `1` | [0.5, 1.5] | Kind "
                       "`kind_params_test_lift`: the rotors' thrust as a fraction of the hover "
                       "thrust m g |\n"));
}

TEST_F(KindParams, TheFactoryReadsThemAndAnAbsentValueIsAnErrorAtItsKey) {
  Scenario s = io::load_scenario(file_with(""));
  s.controller_params = ControllerParamValues{};  // as a scenario made in C++ without them
  try {
    (void)controller_registry().make(s);
    ADD_FAILURE() << "built without its parameter";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "controller.params.thrust_scale: the scenario holds no value "
                                   "for this parameter (it holds none)"));
  }
  const std::optional<ScenarioIssue> issue = check_scenario(s);
  ASSERT_TRUE(issue.has_value());
  EXPECT_EQ(issue->key, "controller.params.thrust_scale");
  // Out of range in C++: refused before the factory sees it, at the key.
  s.controller_params = defaults_of(controller_registry().params(kLift));
  s.controller_params.set("thrust_scale", 9.0);
  const std::optional<ScenarioIssue> range = check_scenario(s);
  ASSERT_TRUE(range.has_value());
  EXPECT_EQ(range->key, "controller.params.thrust_scale");
  EXPECT_EQ(range->message, "expected a number in [0.5, 1.5] (1), got 9");
  EXPECT_THROW((void)controller_registry().make(s), std::invalid_argument);
}

sweep::BaseScenario lift_base() { return sweep::BaseScenario::from(file_with(""), {}); }

TEST_F(KindParams, ASweepOverOneGivesRowsThatDifferAsThePhysicsSays) {
  sweep::SweepDefinition d;
  d.base = lift_base();
  d.params.push_back(sweep::parse_param("controller.params.thrust_scale=0.9,1,1.1"));
  const sweep::SweepPlan plan(d);
  const auto results = sweep::execute(plan, sweep::ExecuteOptions{});
  ASSERT_EQ(results.outcomes.size(), 3U);
  std::vector<double> z;
  for (const sweep::RunOutcome& o : results.outcomes) {
    ASSERT_EQ(o.status, sweep::RunStatus::kOk) << o.message;
    z.push_back(o.summary.final_z_m);
  }
  // (scale - 1) g t^2 / 2 after 1 s: -0.49, 0, +0.49 m, to the integrator's error.
  const double g = 9.81;
  EXPECT_NEAR(z[0], 1.0 - 0.05 * g, 2e-2);
  EXPECT_NEAR(z[1], 1.0, 1e-9);
  EXPECT_NEAR(z[2], 1.0 + 0.05 * g, 2e-2);
  EXPECT_LT(z[0], z[1]);
  EXPECT_LT(z[1], z[2]);
  // results.csv names the key and the value of each row.
  const std::string csv = sweep::results_csv(plan, results.outcomes);
  EXPECT_TRUE(contains(csv, "controller.params.thrust_scale")) << csv;
}

TEST_F(KindParams, ASweepValueOutOfRangeIsARejectedRowNamingTheKey) {
  sweep::SweepDefinition d;
  d.base = lift_base();
  d.params.push_back(sweep::parse_param("controller.params.thrust_scale=1,2"));
  const sweep::SweepPlan plan(d);
  const auto results = sweep::execute(plan, sweep::ExecuteOptions{});
  ASSERT_EQ(results.outcomes.size(), 2U);
  EXPECT_EQ(results.outcomes[0].status, sweep::RunStatus::kOk);
  EXPECT_EQ(results.outcomes[1].status, sweep::RunStatus::kRejected);
  EXPECT_TRUE(contains(results.outcomes[1].message,
                       "controller.params.thrust_scale: expected a number in [0.5, 1.5]"));
}

TEST_F(KindParams, ASweepOfAKeyTheKindDoesNotDeclareIsRefusedBeforeAnyRun) {
  sweep::SweepDefinition d;
  d.base = lift_base();
  d.params.push_back(sweep::parse_param("controller.params.other_gain=1,2"));
  const std::optional<std::string> m =
      error_message<sweep::SweepError>([&] { const sweep::SweepPlan plan(d); });
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(*m, "--param controller.params.other_gain=1,2: controller.params.other_gain: "
                "'other_gain' is a parameter of controller kind kind_params_test_other, not of "
                "controller.kind 'kind_params_test_lift', whose parameters are: thrust_scale, "
                "settle_time");
}

TEST_F(KindParams, TuneVariesOneAndFindsTheValueThePhysicsSays) {
  // final_z = 1 + (scale - 1) g / 2 after 1 s: 1.2 m at scale = 1 + 0.4 / g ~ 1.0408.
  tune::TuneDefinition d;
  d.base = lift_base();
  d.params.push_back(tune::parse_tune_param("controller.params.thrust_scale=0.8:1.2"));
  d.objective = "abs(final_z_m - 1.2)";
  d.budget = 40;
  const tune::Tuner tuner(d);
  const tune::TuneResult r = tuner.run();
  ASSERT_TRUE(r.best_feasible);
  std::set<double> tried;
  for (const tune::Evaluation& e : r.evaluations) tried.insert(e.values[0]);
  EXPECT_GT(tried.size(), 3U);  // it varied the parameter
  const double best = r.evaluations[r.best].values[0];
  EXPECT_NEAR(best, 1.0 + 0.4 / 9.81, 2e-3);
  EXPECT_LT(r.evaluations[r.best].objective, 2e-3);
  EXPECT_EQ(r.best_scenario.controller_params.at("thrust_scale"), best);
}

TEST_F(KindParams, TuneRefusesARangeOutsideTheParametersOwn) {
  tune::TuneDefinition d;
  d.base = lift_base();
  d.params.push_back(tune::parse_tune_param("controller.params.thrust_scale=0.2:1.2"));
  d.objective = "final_z_m";
  const std::optional<std::string> m =
      error_message<tune::TuneError>([&] { const tune::Tuner tuner(d); });
  ASSERT_TRUE(m.has_value());
  EXPECT_TRUE(contains(*m, "--param controller.params.thrust_scale=0.2:1.2: the scenario rejects "
                           "controller.params.thrust_scale = 0.2: --set "
                           "controller.params.thrust_scale=0.2: controller.params.thrust_scale: "
                           "expected a number in [0.5, 1.5] (1), got 0.2"));
}

}  // namespace
