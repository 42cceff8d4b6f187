// One verdict (issue 25): every check that `run` makes on a scenario, the controller's own
// parameter checks included, is made by `validate`, `analyze`, `sweep` (before its first run)
// and `tune` (before its first evaluation), with the same message: file:line: key: expected.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "support/command_fixture.hpp"
#include "support/text_assertions.hpp"

namespace {

namespace fs = std::filesystem;
using quadforce::testing_support::contains;
using quadforce::testing_support::write_file;
using Result = quadforce::testing_support::CommandResult;

class Verdict : public quadforce::testing_support::TempDirTest {
 protected:
  Result quadforce(const std::vector<std::string>& args) const {
    return command(QUADFORCE_CLI, args);
  }
  /// Every command that takes a scenario, on `scenario` with `sets`: each exits 1 with
  /// `message` as its whole stderr, prints nothing and leaves no output directory.
  void every_command_refuses(const std::string& scenario, const std::vector<std::string>& sets,
                             const std::string& message) {
    std::vector<std::string> with_sets;
    for (const std::string& s : sets) with_sets.insert(with_sets.end(), {"--set", s});
    const auto args = [&](std::vector<std::string> a, const std::vector<std::string>& more) {
      a.insert(a.end(), with_sets.begin(), with_sets.end());
      a.insert(a.end(), more.begin(), more.end());
      return a;
    };
    const std::vector<std::vector<std::string>> commands{
        args({"validate", scenario}, {}),
        args({"run", scenario}, {"--out", "out"}),
        args({"analyze", scenario}, {}),
        args({"bench", scenario}, {"--episodes", "1"}),
        args({"sweep", scenario}, {"--param", "vehicle.mass=1,1.1", "--out", "out"}),
        args({"tune", scenario},
             {"--param", "vehicle.mass=1:1.1", "--objective", "final_z_m", "--out", "out"}),
    };
    for (const std::vector<std::string>& c : commands) {
      SCOPED_TRACE(c[0]);
      const Result r = quadforce(c);
      EXPECT_EQ(r.exit_code, 1);
      EXPECT_EQ(r.err, "quadforce: error: " + message + "\n");
      EXPECT_TRUE(r.out.empty()) << r.out;
      EXPECT_FALSE(fs::exists(path("out")));
      EXPECT_FALSE(fs::exists(path("runs")));
    }
  }
};

// force-robust's hybrid mode: a file whose values each pass the loader's ranges, but not the
// hybrid law's checks, which only the controller's construction made (on main, `validate`
// said ok and `analyze` printed poles for it; `sweep` ran it as a rejected row).
constexpr const char* kHybrid = R"(name: hybrid-file
duration: 1
physics_dt: 0.001
control_dt: 0.001
references:
  z: 5
  force: 5
force_control:
  mode: hybrid
  assumed_ceiling:
    height: 5
    stiffness: 1000
  hybrid:
    approach_speed: 0.2
    contact_speed: 0.3
)";

TEST_F(Verdict, TheHybridModesChecksAreEveryCommandsWithTheFileLine) {
  write_file(path("h.yaml"), kHybrid);
  every_command_refuses("h.yaml", {"controller.derivative=measurement"},
                        "h.yaml:15: force_control.hybrid.contact_speed: expected at most "
                        "force_control.hybrid.approach_speed (m/s): the climb slows down to it; "
                        "approach_speed = 0.2 m/s, got 0.3 m/s");
}

TEST_F(Verdict, AKeyTheFileLeavesOutIsReportedAtItsSection) {
  // residual_time_constant's default 1 s is the lead kd/kp = 30/30 s of the derivative on the
  // error: the key is absent, so the message names the line of its section.
  write_file(path("h.yaml"), kHybrid);
  every_command_refuses("h.yaml", {"force_control.hybrid.contact_speed=0.1"},
                        "h.yaml:14: force_control.hybrid.residual_time_constant: expected more "
                        "than the lead kd/kp that the altitude PID's derivative on the error adds "
                        "(controller.altitude.kd / .kp, s); or use controller.derivative "
                        "measurement; kd/kp = 1 s, got 1 s");
}

TEST_F(Verdict, AnOverrideIsNamedAsTheSetThatGaveIt) {
  every_command_refuses("force-robust", {"force_control.engage.mode=always"},
                        "--set force_control.engage.mode=always: force_control.engage.mode: "
                        "expected on_contact with mode hybrid (it engages on contact only)");
}

TEST_F(Verdict, WhatPassesValidateRuns) {
  write_file(path("h.yaml"), kHybrid);
  const Result v = quadforce({"validate", "h.yaml", "--set", "controller.derivative=measurement",
                              "--set", "force_control.hybrid.contact_speed=0.1"});
  ASSERT_EQ(v.exit_code, 0) << v.err;
  EXPECT_TRUE(contains(v.out, "h.yaml: ok: scenario hybrid-file")) << v.out;
  const Result r = quadforce({"run", "h.yaml", "--set", "controller.derivative=measurement", "--set",
                              "force_control.hybrid.contact_speed=0.1", "--out", "out",
                              "--trajectory", "none"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
