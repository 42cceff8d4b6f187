// `quadforce tune` run as a user would: its files, their determinism, the best scenario run
// again, and errors that name the option and leave nothing behind.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <set>
#include <string>
#include <vector>

#include "support/command_fixture.hpp"

namespace {

namespace fs = std::filesystem;
using quadforce::testing_support::CommandResult;
using quadforce::testing_support::names_in;
using quadforce::testing_support::read_file;

class TuneCli : public quadforce::testing_support::TempDirTest {
 protected:
  CommandResult tune(std::vector<std::string> args) const {
    args.insert(args.begin(), "tune");
    return command(QUADFORCE_CLI, args);
  }
};

// paper-altitude cut to 8 s, at a constant altitude reference (see tune_test.cpp): the
// optimum of |final_z_m - 2.5| is the reference 2.5 m.
std::vector<std::string> altitude_tune(const std::string& out) {
  return {"paper-altitude", "--set", "duration=8", "--set", "references.z=2",
          "--param", "references.z=1:4", "--objective", "abs(final_z_m - 2.5)",
          "--constraint", "max_tilt_rad <= 0.01", "--budget", "25", "--threads", "2",
          "--out", out};
}

TEST_F(TuneCli, WritesItsFilesAndTheBestScenarioRunsToTheOptimum) {
  const CommandResult r = tune(altitude_tune("out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(names_in(path("out")),
            (std::set<std::string>{"best.yaml", "convergence.png", "convergence.svg",
                                   "evaluations.csv", "tune.json"}));
  EXPECT_NE(r.out.find("start references.z = 2 (the scenario's value)"), std::string::npos)
      << r.out;
  EXPECT_NE(r.err.find("tune: evaluation 1/25: [2] objective 0.5 g ["), std::string::npos)
      << r.err;

  const std::string csv = read_file(path("out/evaluations.csv"));
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "evaluation,references.z,objective,g1,failed_runs,feasible,best_objective,note");
  const nlohmann::json j = nlohmann::json::parse(read_file(path("out/tune.json")));
  EXPECT_EQ(j["algorithm"], "LN_COBYLA");
  EXPECT_EQ(j["aggregate"], "worst");
  EXPECT_EQ(j["budget"], 25);
  EXPECT_EQ(j["constraints"][0]["g"], "(max_tilt_rad) - 0.01");
  EXPECT_TRUE(j["best"]["feasible"]);
  const double best = j["best"]["values"]["references.z"];
  // 25 evaluations of COBYLA from 2 m with a first step of 0.75 m: within 1 mm (derived in
  // tune_test.cpp for the converged search; 25 evaluations take it below that here).
  EXPECT_NEAR(best, 2.5, 1e-3);

  // best.yaml is a whole scenario: run, it gives the objective that tune reported.
  const CommandResult run = command(QUADFORCE_CLI, {"run", "out/best.yaml", "--out", "again",
                                                    "--trajectory", "none"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json summary = nlohmann::json::parse(read_file(path("again/summary.json")));
  const double final_z = summary["final_z_m"];
  EXPECT_EQ(std::abs(final_z - 2.5), j["best"]["objective"].get<double>());
}

TEST_F(TuneCli, SameCommandGivesTheSameBytes) {
  ASSERT_EQ(tune(altitude_tune("a")).exit_code, 0);
  std::vector<std::string> again = altitude_tune("b");
  again[again.size() - 3] = "1";  // --threads 1: the runs' outcomes do not depend on it
  ASSERT_EQ(tune(again).exit_code, 0);
  for (const char* f : {"best.yaml", "evaluations.csv", "convergence.png", "convergence.svg"}) {
    EXPECT_EQ(read_file(path(std::string("a/") + f)), read_file(path(std::string("b/") + f))) << f;
  }
  // tune.json: the same but for the wall time (and --out, in the command).
  nlohmann::json a = nlohmann::json::parse(read_file(path("a/tune.json")));
  nlohmann::json b = nlohmann::json::parse(read_file(path("b/tune.json")));
  for (nlohmann::json* j : {&a, &b}) {
    j->erase("wall_time_s");
    j->erase("command");
  }
  EXPECT_EQ(a, b);
}

TEST_F(TuneCli, ErrorsNameTheOptionAndWriteNothing) {
  const auto expect_error = [&](std::vector<std::string> args, const std::string& message) {
    const CommandResult r = tune(args);
    EXPECT_EQ(r.exit_code, 1) << r.out;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(path("out")));
    EXPECT_EQ(r.err.find("tune: evaluation"), std::string::npos);  // nothing ran
  };
  std::vector<std::string> a = altitude_tune("out");
  a[8] = "abs(final_z_m - ";
  expect_error(a, "quadforce: error: --objective \"abs(final_z_m - \": ");
  a = altitude_tune("out");
  a[10] = "max_tilt <= 0.01";
  expect_error(a, "--constraint \"max_tilt <= 0.01\": unknown name 'max_tilt'");
  // muParser would assign the metric and give the comma's last operand: always met.
  a = altitude_tune("out");
  a[10] = "max_tilt_rad = 1, 0 <= 0.01";
  expect_error(a, "quadforce: error: --constraint \"max_tilt_rad = 1, 0 <= 0.01\": assignment "
                  "'='; compare with '=='");
  a = altitude_tune("out");
  a[8] = "final_z_m\x1b[2J";
  expect_error(a, "--objective \"final_z_m\\x1b[2J\": control character 0x1b");
  a = altitude_tune("out");
  a[6] = "vehicle.rotor.thrust_max=1:10";
  expect_error(a, "--param vehicle.rotor.thrust_max=1:10: vehicle.rotor.thrust_max is null in "
                  "the scenario");
  a = altitude_tune("out");
  a[6] = "references.z=4:1";
  expect_error(a, "--param references.z=4:1: expected LO < HI");
  a = altitude_tune("out");
  a[6] = "references.zz=1:4";
  expect_error(a, "--param references.zz=1:4: references.zz is not a key of the scenario");
  a = altitude_tune("out");
  a.insert(a.end() - 2, {"--robust", "vehicle.mass=1:2"});
  expect_error(a, "--robust vehicle.mass=1:2: ");
  a = altitude_tune("out");
  a.insert(a.end() - 2, {"--aggregate", "max"});
  expect_error(a, "--aggregate max: expected worst or mean");
  a = altitude_tune("out");
  a.insert(a.end() - 2, {"--algorithm", "LN_NEWUOA"});
  expect_error(a, "--algorithm LN_NEWUOA: expected LN_COBYLA");
}

}  // namespace
