// The optimisation core of `quadforce tune`: known optima, constraints, the robust set's
// aggregation, the penalty, determinism, and errors that name their option.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/tune/metric_value.hpp"
#include "quadforce/tune/tune.hpp"

namespace {

using namespace quadforce;
using tune::TuneDefinition;
using tune::TuneError;
using tune::Tuner;

// paper-altitude cut to 8 s with a constant altitude reference z_r (no contact: the ceiling
// stays at 5 m). Its PD altitude loop (kp = 20, kd = 8, with the vehicle's true weight fed
// forward) has the poles -4 +- 2j: after 8 s the error of the climb from the ground has decayed
// by e^(-32) ~ 1e-14, so final_z_m = z_r to far below the optimiser's tolerance.
TuneDefinition altitude_problem(const std::string& param, const std::string& objective,
                                std::vector<std::string> constraints = {}) {
  TuneDefinition d;
  d.base = sweep::BaseScenario::from(*io::builtin_source("paper-altitude"),
                                     {"duration=8", "references.z=2"});
  d.params.push_back(tune::parse_tune_param(param));
  d.objective = objective;
  d.constraints = std::move(constraints);
  d.budget = 60;
  return d;
}

void expect_error(const TuneDefinition& d, const std::string& expected) {
  try {
    const Tuner t(d);
    ADD_FAILURE() << "no error; expected " << expected;
  } catch (const TuneError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

// The optimiser stops when its step in the normalised space is below 1e-4 (set_xtol_abs), i.e.
// 1e-4 of the 3 m range; the best point is within about two such steps of the optimum.
constexpr double kRange_m = 3.0;
constexpr double kTolerance_m = 2 * 1e-4 * kRange_m;

double best_value(const tune::TuneResult& r) { return r.evaluations[r.best].values[0]; }

TEST(Tune, FindsTheAltitudeReferenceThatHitsATargetAltitude) {
  // Minimise |final_z_m - 2.5 m|: the optimum is z_r = 2.5 m, where the objective is 0.
  const Tuner tuner(altitude_problem("references.z=1:4", "abs(final_z_m - 2.5)"));
  const tune::TuneResult r = tuner.run();
  ASSERT_TRUE(r.best_feasible);
  EXPECT_NEAR(best_value(r), 2.5, kTolerance_m);
  EXPECT_LT(r.evaluations[r.best].objective, kTolerance_m);
  EXPECT_LE(r.evaluations.size(), 60u);
  // It started at the scenario's value, 2 m.
  EXPECT_EQ(r.evaluations[0].values[0], 2.0);
  EXPECT_FALSE(r.start[0].clamped);
}

TEST(Tune, LogRangeFindsTheSameOptimum) {
  const Tuner tuner(altitude_problem("references.z=1:4:log", "(final_z_m - 2.5)^2"));
  const tune::TuneResult r = tuner.run();
  ASSERT_TRUE(r.best_feasible);
  // On the log scale the step 1e-4 is 1e-4 * ln(4) of ln z: at 2.5 m, 2.5 * 1.4e-4 m.
  EXPECT_NEAR(best_value(r), 2.5, 2 * 2.5 * 1e-4 * std::log(4.0));
}

TEST(Tune, ConstraintHoldsAtTheBoundOfTheOptimum) {
  // Maximise the altitude under final_z_m <= 3 m: the optimum is on the bound, z_r = 3 m.
  const Tuner tuner(
      altitude_problem("references.z=1:4", "-final_z_m", {"final_z_m <= 3"}));
  const tune::TuneResult r = tuner.run();
  ASSERT_TRUE(r.best_feasible);
  const tune::Evaluation& b = r.evaluations[r.best];
  ASSERT_EQ(b.g.size(), 1u);
  EXPECT_LE(b.g[0], 0.0);  // the reported best is feasible, never just outside
  EXPECT_NEAR(best_value(r), 3.0, kTolerance_m);
  // Every evaluation's g is final_z_m - 3; feasible exactly when it is <= 0.
  for (const tune::Evaluation& e : r.evaluations) {
    EXPECT_EQ(e.feasible, e.g[0] <= 0.0) << e.index;
  }
}

TEST(Tune, GreaterOrEqualConstraintIsTheMirrorImage) {
  // Minimise the altitude under final_z_m >= 1.5 m: g = 1.5 - final_z_m, the optimum 1.5 m.
  const Tuner tuner(
      altitude_problem("references.z=1:4", "final_z_m", {"final_z_m >= 1.5"}));
  const tune::TuneResult r = tuner.run();
  ASSERT_TRUE(r.best_feasible);
  EXPECT_LE(r.evaluations[r.best].g[0], 0.0);
  EXPECT_NEAR(best_value(r), 1.5, kTolerance_m);
}

TEST(Tune, StartIsClampedIntoTheRange) {
  // The scenario's 2 m is below 2.2:4: the search starts at 2.2 m and says so.
  const Tuner tuner(altitude_problem("references.z=2.2:4", "abs(final_z_m - 2.5)"));
  ASSERT_EQ(tuner.start().size(), 1u);
  EXPECT_TRUE(tuner.start()[0].clamped);
  EXPECT_EQ(tuner.start()[0].scenario_value, 2.0);
  EXPECT_EQ(tuner.start()[0].start, 2.2);
}

TEST(Tune, SameDefinitionGivesTheSameSearch) {
  for (const tune::Algorithm a : {tune::Algorithm::kCobyla, tune::Algorithm::kIsres}) {
    TuneDefinition d =
        altitude_problem("references.z=1:4", "-final_z_m", {"final_z_m <= 3"});
    d.algorithm = a;
    d.budget = 30;
    d.seed = 5;
    const Tuner t1(d);
    const Tuner t2(d);
    const tune::TuneResult r1 = t1.run();
    const tune::TuneResult r2 = t2.run();
    EXPECT_EQ(tune::evaluations_csv(d, r1), tune::evaluations_csv(d, r2))
        << tune::algorithm_name(a);
    EXPECT_EQ(tune::tune_json(t1, r1, {"cmd"}, 0.0).dump(), tune::tune_json(t2, r2, {"cmd"}, 0.0).dump());
  }
}

TEST(Tune, IsresSeedChangesItsDraws) {
  TuneDefinition d = altitude_problem("references.z=1:4", "abs(final_z_m - 2.5)");
  d.algorithm = tune::Algorithm::kIsres;
  d.budget = 12;
  d.seed = 1;
  const std::string a = tune::evaluations_csv(d, Tuner(d).run());
  d.seed = 2;
  const std::string b = tune::evaluations_csv(d, Tuner(d).run());
  EXPECT_NE(a, b);
}

// The robust set: every evaluation is a sweep of it, aggregated as the worst or the mean. Here
// the robust key is the scenario's duration, which changes nothing of the altitude at the end
// but the number of steps: steps = duration / physics_dt.
TEST(Tune, RobustSetIsAggregatedAsWorstOrMean) {
  TuneDefinition d = altitude_problem("references.z=1:4", "steps", {"steps <= 7000"});
  d.robust.push_back(sweep::parse_param("duration=6,7,8"));
  const Tuner worst(d);
  EXPECT_EQ(worst.runs_per_evaluation(), 3u);
  const tune::Evaluation w = worst.evaluate({2.0});
  EXPECT_EQ(w.objective, 8000.0);    // max of 6000, 7000, 8000
  EXPECT_EQ(w.g[0], 1000.0);         // max of -1000, 0, 1000
  EXPECT_FALSE(w.feasible);
  d.aggregate = tune::Aggregate::kMean;
  const tune::Evaluation m = Tuner(d).evaluate({2.0});
  EXPECT_EQ(m.objective, 7000.0);
  EXPECT_EQ(m.g[0], 0.0);
  EXPECT_TRUE(m.feasible);  // g <= 0 is feasible
}

TEST(Tune, NullMetricPenalisesTheEvaluationWithFiniteValues) {
  // No contact under a 5 m ceiling at z_r = 2 m: contact_time_s is null.
  TuneDefinition d =
      altitude_problem("references.z=1:4", "contact_time_s", {"final_z_m <= 3"});
  const tune::Evaluation e = Tuner(d).evaluate({2.0});
  EXPECT_TRUE(e.penalised);
  EXPECT_FALSE(e.feasible);
  EXPECT_EQ(e.failed_runs, 1u);
  EXPECT_EQ(e.objective, tune::kPenalty);
  EXPECT_EQ(e.g, std::vector<double>{tune::kPenalty});
  EXPECT_NE(e.note.find("contact_time_s is null"), std::string::npos) << e.note;
}

TEST(Tune, ARobustRunTheScenarioRefusesIsAnErrorBeforeTheFirstEvaluation) {
  // A robust value the scenario refuses (a negative mass) was a penalised evaluation, each
  // time; it is refused before the first, with the loader's message.
  TuneDefinition d = altitude_problem("references.z=1:4", "final_z_m");
  d.robust.push_back(sweep::parse_param("vehicle.mass=1,-1"));
  expect_error(d, "--robust: the scenario refuses a run of the robust set at the start: "
                  "--set vehicle.mass=-1: vehicle.mass: expected a number in (0, ");
  expect_error(d, "(run 1: vehicle.mass=-1; 1 of the 2 runs checked are refused)");
}

TEST(Tune, TheControllersChecksAreMadeAtTheRangeEndsBeforeTheFirstEvaluation) {
  // force-robust's hybrid mode needs contact_speed <= approach_speed (0.5 m/s): a check only
  // its controller made, in the middle of the search. Now the range end 1 m/s is refused
  // first, with validate's message; and with a robust set too, where the other keys vary.
  TuneDefinition d = altitude_problem("references.z=1:4", "final_z_m");
  d.base = sweep::BaseScenario::from(*io::builtin_source("force-robust"), {"duration=1"});
  d.params = {tune::parse_tune_param("force_control.hybrid.contact_speed=0.01:1")};
  expect_error(d, "--param force_control.hybrid.contact_speed=0.01:1: the scenario rejects "
                  "force_control.hybrid.contact_speed = 1: --set "
                  "force_control.hybrid.contact_speed=1: force_control.hybrid.contact_speed: "
                  "expected at most force_control.hybrid.approach_speed (m/s)");
  d.params = {tune::parse_tune_param("force_control.hybrid.contact_speed=0.01:0.3")};
  d.robust = {sweep::parse_param("force_control.hybrid.approach_speed=0.5,0.2")};
  expect_error(d, "--robust: the scenario refuses a run of the robust set at "
                  "force_control.hybrid.contact_speed = 0.3: ");
  expect_error(d, "approach_speed = 0.2 m/s, got 0.3 m/s");
}

TEST(Tune, BestScenarioHoldsTheBestValues) {
  const Tuner tuner(altitude_problem("references.z=1:4", "abs(final_z_m - 2.5)"));
  const tune::TuneResult r = tuner.run();
  // best.yaml's scenario, read back, has the best value and runs to the same metric.
  const Scenario s = io::load_scenario({"best.yaml", io::scenario_to_yaml(r.best_scenario), "b"});
  EXPECT_EQ(s.references.z_m.initial_value(), best_value(r));
}


TEST(TuneErrors, ExpressionsNameTheirOption) {
  expect_error(altitude_problem("references.z=1:4", "final_z_m +* 2"),
               "--objective \"final_z_m +* 2\": ");
  expect_error(altitude_problem("references.z=1:4", "final_zz"),
               "--objective \"final_zz\": unknown name 'final_zz'; the metrics are: contact_time_s");
  expect_error(altitude_problem("references.z=1:4", "final_z_m", {"final_z <= 3"}),
               "--constraint \"final_z <= 3\": unknown name 'final_z'");
  expect_error(altitude_problem("references.z=1:4", ""), "--objective \"\": the expression is empty");
}

TEST(TuneErrors, ExpressionsHoldOnlyArithmeticOverTheMetrics) {
  // muParser would take each of these: an assignment to a metric, the comma operator (the
  // value of its last operand), so that the constraint below was a constant 5, always met.
  const auto refused = [](const std::string& objective, const std::string& expected) {
    expect_error(altitude_problem("references.z=1:4", objective), expected);
  };
  expect_error(altitude_problem("references.z=1:4", "final_z_m",
                                {"impact_peak_force_N = 20, 5 <= 12"}),
               "--constraint \"impact_peak_force_N = 20, 5 <= 12\": assignment '='; compare with "
               "'=='");
  expect_error(altitude_problem("references.z=1:4", "final_z_m",
                                {"impact_peak_force_N = 20, 5 <= 12"}),
               "(at character 21 of \"impact_peak_force_N = 20, 5\")");
  refused("final_z_m += 1", "--objective \"final_z_m += 1\": assignment '+='");
  refused("final_z_m, 3", "the comma operator ','; a comma only separates the arguments of min, "
                          "max, sum and avg (at character 10 of \"final_z_m, 3\")");
  refused("(final_z_m, 3)", "the comma operator ','; a comma only");
  refused("min((final_z_m, 1), 2)", "the comma operator ','");
  refused("final_z_m > 1 ? 2 : 3", "the character '?'");
  refused("final_z_m\n+ 1", "control character 0x0a");
  refused("final_z_m\n+ 1", "(at character 10 of \"final_z_m\\n+ 1\")");  // echoed, not raw
  refused("final_z_m + x", "unknown name 'x'; the metrics are: contact_time_s");
  refused("abs + 1", "the function 'abs' without '(' after it");
  refused("final_z_m(1)", "'(' after 'final_z_m', which is not a function");
  refused("1)", "')' without a '(' before it (at character 2");
  refused(std::string(1001, '1'), "the expression is longer than 1000 characters");
  // What passes: arithmetic, comparisons, logic, the functions (commas between min's arguments).
  for (const char* ok : {"min(final_z_m, 3, steps) + max(1, 2) - abs(-1) * sqrt(4) / 2 ^ 2",
                         "(final_z_m >= 1) && (final_z_m != 2) || final_z_m == 3",
                         "-.5e-3 + _pi * log10(steps) + ln(2) + sum(1, 2) + avg(3, 4)",
                         " final_z_m\t< 4 "}) {
    SCOPED_TRACE(ok);
    EXPECT_NO_THROW(tune::Expression(ok, "--objective", tune::metric_names()));
  }
  const tune::Expression e("min(final_z_m, 3) + (final_z_m < 2)", "--objective",
                           tune::metric_names());
  EXPECT_EQ(e.evaluate(std::vector<double>{1.5}), 2.5);
}

TEST(TuneErrors, ConstraintsNeedOneComparisonWithANumber) {
  EXPECT_THROW(tune::parse_constraint("final_z_m < 3"), TuneError);
  try {
    tune::parse_constraint("final_z_m <= steps");
    ADD_FAILURE();
  } catch (const TuneError& e) {
    EXPECT_STREQ(e.what(),
                 "--constraint \"final_z_m <= steps\": the right side 'steps' is not a number "
                 "(write EXPR <= NUMBER)");
  }
  EXPECT_THROW(tune::parse_constraint("1 <= final_z_m <= 3"), TuneError);
  const tune::ConstraintText c = tune::parse_constraint(" impact_peak_force_N >= 1e1 ");
  EXPECT_EQ(c.expression, "impact_peak_force_N");
  EXPECT_FALSE(c.at_most);
  EXPECT_EQ(c.bound, 10.0);
}

TEST(TuneErrors, RangesNameTheirOption) {
  const auto message = [](const std::string& arg) {
    try {
      tune::parse_tune_param(arg);
    } catch (const TuneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("vehicle.mass=2:1"), "--param vehicle.mass=2:1: expected LO < HI, got 2 and 1");
  EXPECT_EQ(message("vehicle.mass=0:2:log"),
            "--param vehicle.mass=0:2:log: a log range needs 0 < LO, got LO = 0");
  EXPECT_EQ(message("vehicle.mass=1"),
            "--param vehicle.mass=1: expected a range LO:HI or LO:HI:log (a tuned value is "
            "searched within it)");
  EXPECT_EQ(message("vehicle.mass=1:x"), "--param vehicle.mass=1:x: HI 'x' is not a finite number");
  EXPECT_EQ(message("vehicle.mass=1:2:lin"),
            "--param vehicle.mass=1:2:lin: expected 'log' after LO:HI, got 'lin'");
  // A range the scenario refuses at one end.
  expect_error(altitude_problem("vehicle.mass=-1:2", "final_z_m"),
               "--param vehicle.mass=-1:2: the scenario rejects vehicle.mass = -1: ");
}

TEST(TuneErrors, KeysNameTheirOption) {
  expect_error(altitude_problem("vehicle.masss=1:2", "final_z_m"),
               "--param vehicle.masss=1:2: vehicle.masss is not a key of the scenario (vehicle "
               "has no key masss)");
  // A list, a null and a section are each named for what they are (a null was called a
  // mapping, and a list was told to tune vehicle.inertia.SOMETHING, which is no key).
  expect_error(altitude_problem("vehicle.inertia=1:2", "final_z_m"),
               "--param vehicle.inertia=1:2: vehicle.inertia is a list in the scenario (3 items); "
               "tune takes one number per key, and the items of a list cannot be tuned one by "
               "one");
  expect_error(altitude_problem("vehicle.rotor.thrust_max=1:10", "final_z_m"),
               "--param vehicle.rotor.thrust_max=1:10: vehicle.rotor.thrust_max is null in the "
               "scenario (no value: for a limit, none); tune takes a key that holds a number: "
               "give it one first, e.g. --set vehicle.rotor.thrust_max=NUMBER");
  expect_error(altitude_problem("vehicle.rotor=1:10", "final_z_m"),
               "--param vehicle.rotor=1:10: vehicle.rotor is a section of keys in the scenario, "
               "not a number; tune one of its keys: thrust_min, thrust_max, time_constant");
  TuneDefinition d = altitude_problem("references.z=1:4", "final_z_m");
  d.robust.push_back(sweep::parse_param("vehicle.mas=1,2"));
  expect_error(d, "--robust vehicle.mas=1,2: ");
  d.robust = {sweep::parse_param("references.z=1,2")};
  expect_error(d, "--robust references.z=1,2: references.z is tuned by --param");
  d = altitude_problem("references.z=1:4", "final_z_m");
  d.params.push_back(tune::parse_tune_param("references.z=2:3"));
  expect_error(d, "--param references.z=2:3: references.z is tuned already");
}

TEST(TuneErrors, AlgorithmAndAggregateNames) {
  EXPECT_EQ(tune::parse_algorithm("ln_cobyla"), tune::Algorithm::kCobyla);
  EXPECT_EQ(tune::parse_algorithm("GN_ISRES"), tune::Algorithm::kIsres);
  EXPECT_THROW(tune::parse_algorithm("LN_BOBYQA"), TuneError);
  EXPECT_THROW(tune::parse_aggregate("max"), TuneError);
}

TEST(TuneMetrics, EveryMetricOfTheTableAndOnlyOkRuns) {
  sweep::RunOutcome o;
  o.summary.contact_time_s = 1.0;
  o.summary.force_settling_time_from_start_s = 3.5;
  o.summary.force_settling_after_contact_s = 2.5;
  o.summary.physics_steps = 10;
  EXPECT_EQ(tune::metric_names().size(), metric_fields().size());
  EXPECT_EQ(*tune::metric_value(o, "force_settling_after_contact_s"), 2.5);
  EXPECT_EQ(*tune::metric_value(o, "force_settling_time_from_start_s"), 3.5);
  EXPECT_EQ(*tune::metric_value(o, "steps"), 10.0);
  EXPECT_FALSE(tune::metric_value(o, "impact_peak_force_N").has_value());  // null: no impact
  EXPECT_THROW(tune::metric_value(o, "no_such_metric"), std::invalid_argument);
  for (sweep::RunStatus s : {sweep::RunStatus::kDiverged, sweep::RunStatus::kUnstable,
                             sweep::RunStatus::kNoContact, sweep::RunStatus::kRejected}) {
    o.status = s;
    EXPECT_FALSE(tune::metric_value(o, "steps").has_value()) << sweep::status_name(s);
  }
}

}  // namespace
