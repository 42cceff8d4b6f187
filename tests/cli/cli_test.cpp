// The quadforce binary, run as a user would: exit codes, stdout/stderr, the files it writes
// (and does not write). Every test runs in a fresh temporary directory.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/command_fixture.hpp"
#include "support/text_assertions.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;

using quadforce::testing_support::names_in;
using quadforce::testing_support::read_file;
using quadforce::testing_support::write_file;
using Result = quadforce::testing_support::CommandResult;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream s(line);
  for (std::string f; std::getline(s, f, ',');) fields.push_back(f);
  return fields;
}

/// Column `name` of a trajectory.csv text, as numbers.
std::vector<double> column(const std::string& csv, const std::string& name) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = split(line);
  std::size_t index = header.size();
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) index = i;
  }
  EXPECT_LT(index, header.size()) << "no column " << name;
  std::vector<double> values;
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = split(line);
    if (index < fields.size()) values.push_back(std::stod(fields[index]));
  }
  return values;
}

class Cli : public quadforce::testing_support::TempDirTest {
 protected:
  /// Runs quadforce with these arguments, in the test's directory.
  Result run(const std::vector<std::string>& args) const { return command(QUADFORCE_CLI, args); }
};

using quadforce::testing_support::contains;

/// A failed command: non-zero exit, a message on stderr, and `out` not created.
void expect_failure(const Result& r, const fs::path& out, const std::vector<std::string>& causes) {
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(contains(r.err, "quadforce: error: "));
  for (const std::string& c : causes) EXPECT_TRUE(contains(r.err, c));
  EXPECT_FALSE(fs::exists(out)) << out << " exists after a failed command";
}

TEST_F(Cli, Version) {
  const Result r = run({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(std::regex_match(r.out, std::regex("quadforce [0-9]+\\.[0-9]+\\.[0-9]+\n"))) << r.out;
}

TEST_F(Cli, ListShowsTheBuiltinScenarios) {
  const Result r = run({"list"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::vector<std::string> names;
  for (std::string line; std::getline(lines, line);) names.push_back(line.substr(0, line.find(' ')));
  EXPECT_EQ(names, (std::vector<std::string>{"force-robust", "paper-altitude", "paper-force",
                                             "paper-force-damped", "press-offset-tool",
                                             "take-off-and-land", "wall-press"}))
      << r.out;
  EXPECT_TRUE(contains(r.out, "Table 1 / Fig. 5"));
  EXPECT_TRUE(contains(r.out, "Table 2 / Fig. 6"));
}

TEST_F(Cli, HelpOnEverySubcommand) {
  const Result top = run({"--help"});
  EXPECT_EQ(top.exit_code, 0);
  for (const char* sub : {"run", "list", "validate", "replay", "bench", "plot"}) {
    EXPECT_TRUE(contains(top.out, sub));
  }
  const std::vector<std::pair<std::string, std::vector<std::string>>> subcommands{
      {"run", {"--set", "--out"}},
      {"list", {}},
      {"validate", {"--set", "--print"}},
      {"replay", {"--inputs", "--set", "--out"}},
      {"bench", {"--episodes", "--lanes", "--json", "--set"}},
      {"plot", {"--out", "--label"}}};
  for (const auto& [sub, options] : subcommands) {
    SCOPED_TRACE(sub);
    const Result r = run({sub, "--help"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "Usage:"));
    EXPECT_TRUE(contains(r.out, "quadforce " + sub + " [OPTIONS]"));
    for (const std::string& o : options) EXPECT_TRUE(contains(r.out, o));
    EXPECT_TRUE(r.err.empty()) << r.err;
  }
}

TEST_F(Cli, UsageErrorsExitNonZero) {
  EXPECT_NE(run({}).exit_code, 0);
  EXPECT_NE(run({"fly"}).exit_code, 0);
  EXPECT_NE(run({"run"}).exit_code, 0);                                  // no scenario
  EXPECT_NE(run({"replay", "paper-force"}).exit_code, 0);                // no --inputs
  EXPECT_NE(run({"bench", "paper-force", "--episodes", "0"}).exit_code, 0);
  EXPECT_NE(run({"run", "paper-force", "--bogus"}).exit_code, 0);
  EXPECT_FALSE(fs::exists(path("runs")));
}

TEST_F(Cli, RunWritesTheThreeFiles) {
  const Result r = run({"run", "paper-force", "--set", "duration=11", "--out", "out"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "scenario paper-force: 11 s"));
  EXPECT_TRUE(contains(r.out, "contact_time_s"));
  EXPECT_TRUE(contains(r.out, "wrote out/trajectory.csv, summary.json, scenario.yaml"));

  EXPECT_EQ(names_in(path("out")),
            (std::set<std::string>{"scenario.yaml", "summary.json", "trajectory.csv"}));

  const std::string csv = read_file(path("out/trajectory.csv"));
  EXPECT_EQ(csv.rfind("t,x,y,z,vx,vy,vz,roll,pitch,yaw,p,q,r,F_F,F_B,F_R,F_L,f_contact,"
                      "f_measured,f_desired,z_ref,z_c,z_cmd,yaw_ref", 0), 0u);
  EXPECT_EQ(column(csv, "t").size(), 11001u);  // t = 0 ... 11 s every 1 ms
  EXPECT_EQ(column(csv, "t").back(), 11.0);

  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(read_file(path("out/summary.json")));
  std::vector<std::string> keys;
  for (const auto& item : j.items()) keys.push_back(item.key());
  // docs/outputs.md: "Its keys are always in this order".
  EXPECT_EQ(keys, (std::vector<std::string>{
                      "scenario", "duration_s", "physics_dt_s", "control_dt_s",
                      "surface_normal", "surface_distance_m", "surface_stiffness_N_per_m",
                      "status", "contact_time_s", "force_settling_after_contact_s",
                      "force_settling_time_from_start_s", "impact_peak_force_N",
                      "impact_peak_time_s", "peak_force_N", "peak_force_time_s",
                      "force_overshoot_N", "contact_losses", "force_error_zero_crossings",
                      "force_rms_error_N", "rotor_saturation_s", "final_force_N", "final_z_m",
                      "max_penetration_m", "max_tilt_rad", "yaw_rmse_rad",
                      "tool_lateral_drift_m", "slip_time_s", "plane0_peak_force_N",
                      "plane0_max_penetration_m", "plane1_peak_force_N",
                      "plane1_max_penetration_m", "plane2_peak_force_N",
                      "plane2_max_penetration_m", "steps",
                      "diverged_time_s", "diverged_cause", "wall_time_s"}));
  EXPECT_EQ(j.at("scenario"), "paper-force");
  EXPECT_EQ(j.at("duration_s"), 11.0);
  EXPECT_EQ(j.at("physics_dt_s"), 0.001);
  EXPECT_EQ(j.at("control_dt_s"), 0.001);
  EXPECT_TRUE(j.at("steps").is_number_integer());
  EXPECT_EQ(j.at("steps"), 11000);
  EXPECT_EQ(j.at("surface_normal"), nlohmann::ordered_json::array({0.0, 0.0, -1.0}));
  EXPECT_EQ(j.at("surface_distance_m"), 5.0);
  EXPECT_EQ(j.at("surface_stiffness_N_per_m"), 1000.0);
  ASSERT_TRUE(j.at("contact_time_s").is_number());  // reference step to the ceiling at 10 s
  EXPECT_GT(j.at("contact_time_s").get<double>(), 10.0);
  EXPECT_LT(j.at("contact_time_s").get<double>(), 11.0);
  EXPECT_GT(j.at("peak_force_N").get<double>(), 0.0);
  EXPECT_EQ(j.at("force_overshoot_N").get<double>(), j.at("peak_force_N").get<double>() - 5.0);
  // 1 s after contact the force is still far from 5 N: not settled.
  EXPECT_TRUE(j.at("force_settling_time_from_start_s").is_null());
  EXPECT_TRUE(j.at("force_settling_after_contact_s").is_null());
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_TRUE(j.at("contact_losses").is_number_integer());
  EXPECT_TRUE(j.at("diverged_time_s").is_null());
  EXPECT_TRUE(j.at("diverged_cause").is_null());
  EXPECT_TRUE(j.at("final_force_N").is_number());
  EXPECT_NEAR(j.at("final_z_m").get<double>(), 5.0, 0.02);
  EXPECT_GE(j.at("max_tilt_rad").get<double>(), 0.0);
  EXPECT_GE(j.at("yaw_rmse_rad").get<double>(), 0.0);
  EXPECT_GT(j.at("wall_time_s").get<double>(), 0.0);
  // The trajectory and the summary agree.
  const std::vector<double> z = column(csv, "z");
  EXPECT_EQ(z.back(), j.at("final_z_m").get<double>());

  const std::string yaml = read_file(path("out/scenario.yaml"));
  EXPECT_TRUE(contains(yaml, "name: paper-force\n"));
  EXPECT_TRUE(contains(yaml, "duration: 11"));
}

TEST_F(Cli, RerunningTheResolvedScenarioGivesTheSameTrajectory) {
  ASSERT_EQ(run({"run", "paper-force", "--set", "duration=11", "--out", "first"}).exit_code, 0);
  const Result again = run({"run", "first/scenario.yaml", "--out", "second"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const std::string a = read_file(path("first/trajectory.csv"));
  EXPECT_GT(a.size(), 1000000u);
  EXPECT_TRUE(a == read_file(path("second/trajectory.csv")));
  EXPECT_EQ(read_file(path("first/scenario.yaml")), read_file(path("second/scenario.yaml")));
  nlohmann::json s1 = nlohmann::json::parse(read_file(path("first/summary.json")));
  nlohmann::json s2 = nlohmann::json::parse(read_file(path("second/summary.json")));
  s1.erase("wall_time_s");
  s2.erase("wall_time_s");
  EXPECT_EQ(s1, s2);
}

TEST_F(Cli, TwoRunsAreByteIdentical) {
  ASSERT_EQ(run({"run", "paper-force", "--set", "duration=11", "--out", "a"}).exit_code, 0);
  ASSERT_EQ(run({"run", "paper-force", "--set", "duration=11", "--out", "b"}).exit_code, 0);
  EXPECT_TRUE(read_file(path("a/trajectory.csv")) == read_file(path("b/trajectory.csv")));
  EXPECT_EQ(read_file(path("a/scenario.yaml")), read_file(path("b/scenario.yaml")));
}

TEST_F(Cli, DefaultOutputDirectoryIsRunsName) {
  const Result r = run({"run", "paper-altitude", "--set", "duration=0.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(path("runs/paper-altitude/trajectory.csv")));
  EXPECT_TRUE(fs::exists(path("runs/paper-altitude/summary.json")));
  EXPECT_TRUE(fs::exists(path("runs/paper-altitude/scenario.yaml")));
}

TEST_F(Cli, UnknownScenarioName) {
  const Result r = run({"run", "paper-forse", "--out", "out"});
  expect_failure(r, path("out"),
                 {"paper-forse: no such file and no built-in scenario of that name",
                  "paper-altitude", "paper-force"});
}

TEST_F(Cli, BadOverride) {
  expect_failure(run({"run", "paper-force", "--set", "vehicle.mass=-1", "--out", "out"}),
                 path("out"), {"--set vehicle.mass=-1: vehicle.mass: expected a number in (0, "});
  expect_failure(run({"run", "paper-force", "--set", "vehicle.mas=1", "--out", "out"}),
                 path("out"), {"--set vehicle.mas=1: vehicle.mas: unknown key 'mas'"});
  expect_failure(run({"run", "paper-force", "--set", "duration", "--out", "out"}), path("out"),
                 {"--set duration: expected key.path=value"});
  EXPECT_FALSE(fs::exists(path("runs")));
}

TEST_F(Cli, ControllerParamsOfAKindWithoutParametersAreRefusedAndSchemaSaysSo) {
  // The quadforce command registers only paper, which declares no parameters
  // (tests/kinds and tests/install run kinds that do).
  expect_failure(run({"run", "paper-force", "--set", "controller.params.gain=1", "--out", "out"}),
                 path("out"),
                 {"--set controller.params.gain=1: controller.params.gain: unknown key 'gain'; "
                  "the parameters of controller kind 'paper' are: none"});
  expect_failure(run({"sweep", "paper-force", "--param", "controller.params.gain=1,2", "--out",
                      "out"}),
                 path("out"), {"--param controller.params.gain=1,2: controller.params.gain: "
                               "unknown key 'gain'"});
  const Result schema = run({"schema"});
  EXPECT_EQ(schema.exit_code, 0) << schema.err;
  EXPECT_TRUE(contains(schema.out, "\ncontroller.params\n  type: mapping; unit: —; default: each "
                                   "parameter's default; accepted: the parameters of the kind "
                                   "controller.kind names\n"));
  EXPECT_TRUE(contains(schema.out, "  kind paper: the paper's controller (eq. 3-13): PID altitude "
                                   "and attitude, admittance force loop; runs in SIMD lanes\n"
                                   "    no parameters\n"));
}

TEST_F(Cli, DivergingRunWritesItsFilesUpToTheDivergenceAndExitsThree) {
  // The roll loop's kd/Ixx = 4 / 0.0128 = 312 1/s times a 10 ms control period is 3.1 > 2: the
  // discretised D term is unstable, so a 0.01 rad initial roll grows until the envelope trips.
  const std::vector<std::string> coarse{"run", "paper-force", "--set", "duration=3",
                                        "--set", "initial.attitude=[0.01, 0, 0]",
                                        "--set", "control_dt=0.01", "--out", "out"};
  const Result r = run(coarse);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_TRUE(contains(r.err, "quadforce: error: simulation diverged at t = ")) << r.err;
  EXPECT_TRUE(contains(r.err, "exceeds envelope.")) << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.err, m, std::regex("t = ([0-9.e+-]+) s: (.+)"))) << r.err;
  const double t = std::stod(m[1].str());
  EXPECT_GT(t, 0.01);  // it grows: not a failure at the first step
  EXPECT_LT(t, 3.0);
  EXPECT_FALSE(m[2].str().empty());
  EXPECT_FALSE(fs::exists(path("runs")));

  // The files are there, for the failure to be looked at.
  EXPECT_EQ(names_in(path("out")),
            (std::set<std::string>{"scenario.yaml", "summary.json", "trajectory.csv"}));
  const nlohmann::json j = nlohmann::json::parse(read_file(path("out/summary.json")));
  EXPECT_EQ(j.at("status"), "diverged");
  EXPECT_EQ(j.at("diverged_time_s").get<double>(), t);
  EXPECT_TRUE(contains(m[2].str(), j.at("diverged_cause").get<std::string>()));
  // One RK4 step of 1 ms per tick up to the divergence.
  EXPECT_NEAR(j.at("steps").get<double>() * 1e-3, t, 1e-9);
  // The trajectory ends before the divergence (every 1 ms output sample up to t - 1 ms), and
  // holds no NaN: the state that left the envelope is not written.
  const std::string csv = read_file(path("out/trajectory.csv"));
  const std::vector<double> times = column(csv, "t");
  ASSERT_FALSE(times.empty());
  EXPECT_LT(times.back(), t);
  EXPECT_NEAR(times.back(), t - 1e-3, 1e-9);
  EXPECT_EQ(csv.find("nan"), std::string::npos);
  EXPECT_EQ(csv.find("inf"), std::string::npos);

  // With the paper's 1 ms control period the same start is stable.
  std::vector<std::string> fine = coarse;
  fine[7] = "control_dt=0.001";
  fine.back() = "fine";
  const Result ok = run(fine);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(path("fine/trajectory.csv")));
}

TEST_F(Cli, DivergedRunIntoAnExistingDirectoryLeavesItsOtherFilesAlone) {
  fs::create_directory(path("out"));
  write_file(path("out/keep.txt"), "mine");
  // 10 ms control with the Table 2 roll gains is unstable (kd dt / Ixx = 3.1 > 2): the run
  // diverges part way, after the output directory was claimed; its files join keep.txt.
  const Result r = run({"run", "paper-force", "--set", "duration=3", "--set", "control_dt=0.01",
                        "--set", "initial.attitude=[0.01, 0, 0]", "--out", "out"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(contains(r.err, "simulation diverged at t = ")) << r.err;
  EXPECT_EQ(names_in(path("out")),
            (std::set<std::string>{"keep.txt", "scenario.yaml", "summary.json",
                                   "trajectory.csv"}));
  EXPECT_EQ(read_file(path("out/keep.txt")), "mine");
}

TEST_F(Cli, OutputPathThatIsAFile) {
  write_file(path("taken"), "x");
  const Result r = run({"run", "paper-force", "--set", "duration=0.5", "--out", "taken"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(contains(r.err, "taken: exists and is not a directory"));
  EXPECT_EQ(read_file(path("taken")), "x");
}

TEST_F(Cli, ValidateGoodAndBadFiles) {
  write_file(path("good.yaml"),
             "duration: 2.0\nphysics_dt: 0.001\ncontrol_dt: 0.002\nreferences:\n  z: 1.0\n");
  const Result good = run({"validate", "good.yaml"});
  EXPECT_EQ(good.exit_code, 0) << good.err;
  EXPECT_TRUE(contains(good.out, "good.yaml: ok: scenario good, 2000 physics steps, control every "
                                 "2 step(s), output every 2 (1001 samples: about 321 kB as CSV, "
                                 "257 kB as NPY)"));
  EXPECT_FALSE(fs::exists(path("runs")));

  write_file(path("bad.yaml"),
             "duration: 2.0\nphysics_dt: 0.001\ncontrol_dt: 0.002\nreferences:\n  z: 1.0\n"
             "vehicle:\n  mass: -3\n");
  const Result bad = run({"validate", "bad.yaml"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_TRUE(contains(bad.err, "bad.yaml:7: vehicle.mass: expected a number in (0, "));

  write_file(path("broken.yaml"), "duration: 2.0\nphysics_dt: [0.001\n");
  const Result broken = run({"validate", "broken.yaml"});
  EXPECT_NE(broken.exit_code, 0);
  EXPECT_TRUE(std::regex_search(broken.err, std::regex("broken\\.yaml:[0-9]+: malformed YAML")))
      << broken.err;

  const Result missing = run({"validate", "missing.yaml"});
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_TRUE(contains(missing.err, "missing.yaml: no such file"));

  const Result overridden = run({"validate", "good.yaml", "--set", "control_dt=0.0015"});
  EXPECT_NE(overridden.exit_code, 0);
  EXPECT_TRUE(contains(overridden.err, "--set control_dt=0.0015: control_dt: expected an integer "
                                     "multiple of physics_dt"));
}

TEST_F(Cli, ValidatePrintIsTheScenarioThatRunWrites) {
  const Result printed = run({"validate", "paper-force", "--set", "duration=0.5", "--print"});
  ASSERT_EQ(printed.exit_code, 0) << printed.err;
  ASSERT_EQ(run({"run", "paper-force", "--set", "duration=0.5", "--out", "out"}).exit_code, 0);
  EXPECT_EQ(printed.out, read_file(path("out/scenario.yaml")));
}

constexpr double kG = 9.81;

TEST_F(Cli, ReplayHoverKeepsTheAltitude) {
  // m g / 4 per rotor for the default 1 kg vehicle.
  write_file(path("hover.csv"), "t,F_F,F_B,F_R,F_L\n0,2.4525,2.4525,2.4525,2.4525\n");
  const Result r = run({"replay", "--inputs", "hover.csv", "paper-force", "--set", "duration=2",
                        "--set", "initial.position=[0, 0, 1]", "--set", "references.z=1",
                        "--out", "out"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = read_file(path("out/trajectory.csv"));
  const std::vector<double> z = column(csv, "z");
  const std::vector<double> vz = column(csv, "vz");
  ASSERT_EQ(z.size(), 2001u);
  // Tolerance. Level attitude and equal rotors give no torque, so the attitude stays exactly
  // level and the only vertical acceleration is the rounding residual of sum(F)/m - g: each of
  // the four additions and the division rounds by at most eps/2 relative to ~g, so
  // |a| <= 5 eps g ~= 1.1e-14 m/s^2. Over T = 2 s that moves z by at most a T^2 / 2 ~= 2.2e-14 m
  // and vz by a T ~= 2.2e-14 m/s. Each of the 2000 RK4 steps also rounds z (|z| ~= 1 m) by at
  // most ~2 eps ~= 4.4e-16 m: 8.9e-13 m in all. Hence ~9.1e-13 m for z; vz has no such
  // accumulation beyond a T, bounded here by 2 a T.
  constexpr double eps = 2.220446049250313e-16;
  constexpr double T = 2.0;
  constexpr double steps = 2000.0;
  constexpr double a_max = 5.0 * eps * kG;
  constexpr double z_tolerance = a_max * T * T / 2.0 + steps * 2.0 * eps * 1.0;
  constexpr double vz_tolerance = 2.0 * a_max * T;
  for (std::size_t i = 0; i < z.size(); ++i) {
    ASSERT_NEAR(z[i], 1.0, z_tolerance) << "row " << i + 2;
    ASSERT_NEAR(vz[i], 0.0, vz_tolerance) << "row " << i + 2;
  }
  for (const char* c : {"x", "y", "roll", "pitch", "yaw", "p", "q", "r"}) {
    for (double v : column(csv, c)) ASSERT_EQ(v, 0.0) << c;
  }
  for (double f : column(csv, "F_F")) ASSERT_EQ(f, 2.4525);
  for (double zc : column(csv, "z_c")) ASSERT_EQ(zc, 0.0);
  const nlohmann::json j = nlohmann::json::parse(read_file(path("out/summary.json")));
  EXPECT_TRUE(j.at("contact_time_s").is_null());
}

TEST_F(Cli, ReplayHoldsEachRowUntilTheNext) {
  // Hover for 1 s, then 0.5 N more per rotor: a = 2 N / 1 kg for the last second, so
  // z(2) = 1 + a/2 = 2 m and vz(2) = 2 m/s (RK4 is exact for a constant acceleration).
  write_file(path("climb.csv"),
             "t,F_F,F_B,F_R,F_L\n0,2.4525,2.4525,2.4525,2.4525\n1,2.9525,2.9525,2.9525,2.9525\n");
  const Result r = run({"replay", "--inputs", "climb.csv", "paper-force", "--set", "duration=2",
                        "--set", "initial.position=[0, 0, 1]", "--set", "references.z=1",
                        "--out", "out"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = read_file(path("out/trajectory.csv"));
  const std::vector<double> z = column(csv, "z");
  const std::vector<double> vz = column(csv, "vz");
  ASSERT_EQ(z.size(), 2001u);
  EXPECT_NEAR(z[1000], 1.0, 1e-12);  // t = 1 s: still hovering
  EXPECT_NEAR(z.back(), 2.0, 1e-9);
  EXPECT_NEAR(vz.back(), 2.0, 1e-9);
  EXPECT_NEAR(z[1500], 1.0 + 0.25, 1e-9);  // t = 1.5 s
}

TEST_F(Cli, ReplayWithAMalformedInputFile) {
  write_file(path("bad.csv"), "t,F_F,F_B,F_R,F_L\n0,1,1,1,1\n0.5,1,1,one,1\n");
  const Result r = run({"replay", "--inputs", "bad.csv", "--set", "duration=1", "--out", "out"});
  expect_failure(r, path("out"), {"bad.csv:3: column F_R: expected a finite number (N), got 'one'"});

  const Result missing =
      run({"replay", "--inputs", "none.csv", "paper-force", "--set", "duration=1", "--out", "out"});
  expect_failure(missing, path("out"), {"none.csv: cannot read the rotor input file"});
  EXPECT_FALSE(fs::exists(path("runs")));
}

TEST_F(Cli, BenchJson) {
  const Result r = run({"bench", "paper-force", "--episodes", "2", "--json", "--set", "duration=1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("scenario"), "paper-force");
  EXPECT_EQ(j.at("episodes"), 2);
  EXPECT_EQ(j.at("steps"), 2000);
  EXPECT_EQ(j.at("steps_per_episode"), 1000);
  const double wall = j.at("wall_time_s").get<double>();
  const double rate = j.at("steps_per_second").get<double>();
  EXPECT_GT(wall, 0.0);
  EXPECT_GT(rate, 0.0);
  EXPECT_NEAR(rate * wall, 2000.0, 1e-6);
  EXPECT_DOUBLE_EQ(j.at("wall_time_per_episode_s").get<double>(), wall / 2.0);
  EXPECT_FALSE(fs::exists(path("runs")));  // bench writes nothing

  const Result text = run({"bench", "paper-force", "--episodes", "1", "--set", "duration=0.5"});
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_TRUE(contains(text.out, "1 episodes of 500 physics steps"));
}

TEST_F(Cli, BenchInLanes) {
  // 6 episodes in lanes of 4: a batch of four, then one of two; every step is counted.
  const Result r = run({"bench", "paper-force", "--episodes", "6", "--lanes", "4", "--json",
                        "--set", "duration=0.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("lanes"), 4);
  EXPECT_EQ(j.at("steps"), 3000);

  EXPECT_NE(run({"bench", "paper-force", "--lanes", "3"}).exit_code, 0);
  // Motor lag in lanes works; a tool away from the centre of gravity cannot use them.
  EXPECT_EQ(run({"bench", "paper-force", "--lanes", "4", "--episodes", "4", "--set",
                 "duration=0.2", "--set", "vehicle.rotor.time_constant=0.02"})
                .exit_code,
            0);
  const Result tool = run({"bench", "paper-force", "--lanes", "4", "--set", "duration=0.2",
                           "--set", "vehicle.tool_offset=[0, 0, 0.1]"});
  EXPECT_NE(tool.exit_code, 0);
  EXPECT_TRUE(contains(tool.err, "cannot run in lanes")) << tool.err;
}

}  // namespace

TEST_F(Cli, ValidateRefusesAStepCountPastTheLimit) {
  // It said "ok" with -9223372036854775808 physics steps, and run never ended.
  const Result r = run({"validate", "paper-force", "--set", "duration=1e20"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "quadforce: error: --set duration=1e20: duration: expected at most "
                              "10000000000 physics steps"));
  EXPECT_EQ(r.out, "");
  const Result big = run({"validate", "paper-force", "--set", "duration=1e9"});
  EXPECT_EQ(big.exit_code, 1);
  EXPECT_TRUE(contains(big.err, "got 1000000000 s / 0.001 s = 1e+12 steps"));
}

TEST_F(Cli, ValidateRefusesAnEndlessFile) {
  // It read /dev/zero until the memory ran out.
  const Result r = run({"validate", "/dev/zero"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "quadforce: error: /dev/zero: the scenario file is larger than the "
                              "limit of 1048576 bytes"));
}

TEST_F(Cli, RunRefusesATrajectoryLargerThanMemoryBeforeRunning) {
  // 10^10 samples: terabytes as CSV or NPY, more than any machine this runs on. It died with a
  // bare std::bad_alloc; now the message says what to do, and the run does not start.
  const std::vector<std::pair<std::string, std::string>> advice{
      {"csv", "use --trajectory npy (256 bytes per sample) or none, or an output.dt at least"},
      {"npy", "use --trajectory none, or an output.dt at least"}};
  for (const auto& [format, what_to_do] : advice) {
    const Result r = run({"run", "paper-force", "--set", "duration=1e7", "--trajectory", format,
                          "--out", "out"});
    expect_failure(r, path("out"), {"--trajectory " + format + ": the run of "
                                        "10000000001 samples needs about",
                                    "of memory", what_to_do});
    EXPECT_EQ(r.out, "");
  }
}

TEST_F(Cli, RunRefusesLogsLargerThanMemoryBeforeRunning) {
  // 10^8 samples: the NPY alone is 26 GB; the logs made of it at the end (about 1.8 kB per
  // sample for run.mcap, 0.3 kB for view.html's plots) are counted before the run starts.
  const Result r = run({"run", "paper-force", "--set", "duration=1e5", "--trajectory", "none",
                        "--log", "mcap,view", "--out", "out"});
  expect_failure(r, path("out"),
                 {"--trajectory none --log mcap,view: the run of 100000001 samples needs about",
                  "(the samples kept for the logs 25.6 GB, run.mcap ", ", view.html ",
                  "use --trajectory none without --log, or an output.dt at least"});
  EXPECT_EQ(r.out, "");
}

// GCC says __SANITIZE_ADDRESS__, clang __has_feature(address_sanitizer).
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define QUADFORCE_TEST_UNDER_ASAN 1
#endif
#endif
#if !defined(__SANITIZE_ADDRESS__) && !defined(QUADFORCE_TEST_UNDER_ASAN)
TEST_F(Cli, OutOfMemoryIsSaidAsSuch) {
  // An address-space limit (ulimit -v) that the up-front check does not see: the allocation
  // fails inside, and the message says what happened and what to make smaller. (Not under
  // ASan, which reserves terabytes of address space at start.)
  const std::string line = "cd " + quadforce::testing_support::shell_quoted(dir_.string()) +
                           " && ulimit -v 400000 && " +
                           quadforce::testing_support::shell_quoted(QUADFORCE_CLI) +
                           " run paper-force --set duration=2000 --out out >out.txt 2>err.txt";
  const int status = std::system(line.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string err = read_file(path("err.txt"));
  EXPECT_TRUE(contains(err, "quadforce: error: out of memory: the system could not give this "
                            "command the memory it asked for; make the work smaller"))
      << err;
  EXPECT_FALSE(contains(err, "std::bad_alloc")) << err;
  EXPECT_FALSE(fs::exists(path("out")));
}
#endif

TEST_F(Cli, ReplayReadErrorsCarryTheCause) {
  const Result r = run({"replay", "--inputs", "none.csv", "--out", "out"});
  expect_failure(r, path("out"), {"none.csv: cannot read the rotor input file: No such file or "
                                  "directory"});
}
