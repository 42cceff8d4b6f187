// `quadforce analyze`, run as a user would: the text report, --json, --set, and the errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/command_fixture.hpp"
#include "support/text_assertions.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace {

using quadforce::testing_support::contains;
using quadforce::testing_support::starts_with;
using Result = quadforce::testing_support::CommandResult;

class Analyze : public quadforce::testing_support::TempDirTest {
 protected:
  Result quadforce(const std::vector<std::string>& args) const {
    return command(QUADFORCE_CLI, args);
  }
};

TEST_F(Analyze, PrintsThePolesTheForceTimeConstantAndStability) {
  const Result r = quadforce({"analyze", "paper-force"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  for (const char* part : {"analyze paper-force:", "k_e = 1000 N/m", "derivative on error",
                           "z_c = Q(s) (f_d - f_e)", "altitude_error_integral (m s)",
                           "<- dominates the force", "<- slowest", "damping 0.448",
                           "force time constant: 14.92 s", "stable: yes",
                           "sampled at control_dt = 0.001 s"}) {
    EXPECT_TRUE(contains(r.out, part)) << part << "\n" << r.out;
  }
  EXPECT_TRUE(contains(quadforce({"--help"}).out, "analyze"));
}

TEST_F(Analyze, JsonHasTheMatrixAndThePolesAndSetChangesTheLoop) {
  const Result r = quadforce({"analyze", "paper-force", "--json", "--set",
                              "force_control.correction_sign=literal_epsilon"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("scenario"), "paper-force");
  EXPECT_EQ(j.at("states").size(), 5u);
  EXPECT_EQ(j.at("A").size(), 5u);
  EXPECT_EQ(j.at("A").at(0).size(), 5u);
  EXPECT_EQ(j.at("poles").size(), 5u);
  EXPECT_FALSE(j.at("stable").get<bool>());
  EXPECT_FALSE(j.at("sampled").at("stable").get<bool>());
  EXPECT_GT(j.at("poles").at(0).at("re_per_s").get<double>(), 0.0);
  EXPECT_TRUE(j.at("poles").at(0).at("damping_ratio").is_null());  // a real pole
}

TEST_F(Analyze, ErrorsNameTheKey) {
  const Result bad_set = quadforce({"analyze", "paper-force", "--set", "vehicle.mas=1"});
  EXPECT_EQ(bad_set.exit_code, 1);
  EXPECT_TRUE(starts_with(bad_set.err, "quadforce: error: ")) << bad_set.err;
  EXPECT_TRUE(contains(bad_set.err, "vehicle.mas")) << bad_set.err;
  const Result wall = quadforce({"analyze", "paper-force", "--set",
                                 "environment.surface.normal=[1,0,0]"});
  EXPECT_EQ(wall.exit_code, 1);
  EXPECT_TRUE(contains(wall.err, "quadforce: error: --set environment.surface.normal=[1,0,0]: "
                                 "environment.surface.normal: the contact analysis is of a "
                                 "ceiling, normal [0, 0, -1]")) << wall.err;
  EXPECT_TRUE(contains(wall.err, "got [1, 0, 0]")) << wall.err;
  EXPECT_TRUE(wall.out.empty());
}

TEST_F(Analyze, RefusesWhatRunRefusesWithTheSameMessage) {
  // The hybrid mode's own checks were made only by its controller: analyze printed the poles
  // of a loop that `run` refuses to fly.
  for (const char* command : {"analyze", "run", "validate"}) {
    SCOPED_TRACE(command);
    const Result r = quadforce({command, "force-robust", "--set",
                                "force_control.hybrid.contact_speed=1"});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.err, "quadforce: error: --set force_control.hybrid.contact_speed=1: "
                     "force_control.hybrid.contact_speed: expected at most "
                     "force_control.hybrid.approach_speed (m/s): the climb slows down to it; "
                     "approach_speed = 0.5 m/s, got 1 m/s\n");
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

TEST_F(Analyze, ItsOwnRefusalsNameTheFileLineAsTheLoadersDo) {
  quadforce::testing_support::write_file(path("wall.yaml"), R"(name: wall
duration: 1
physics_dt: 0.001
control_dt: 0.001
references:
  z: 5
environment:
  surface:
    normal: [1, 0, 0]
)");
  const Result r = quadforce({"analyze", "wall.yaml"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(starts_with(r.err, "quadforce: error: wall.yaml:9: environment.surface.normal: the "
                                 "contact analysis is of a ceiling")) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST_F(Analyze, APoleWithinTheNumericalToleranceOfTheAxisIsMarginal) {
  // An undamped filter (b = k = 0) leaves a pair on the imaginary axis; its computed real part
  // is -6e-14 1/s, which on main was "stable: yes". It is marginal: its sign is rounding.
  const std::vector<std::string> undamped{"analyze", "paper-force", "--set",
                                          "force_control.filter.b=0", "--set",
                                          "force_control.filter.k=0"};
  const Result r = quadforce(undamped);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "stable: MARGINAL (a pole with |Re| <= ")) << r.out;
  EXPECT_TRUE(contains(r.err, "quadforce: warning: the pole -")) << r.err;
  EXPECT_TRUE(contains(r.err, "i 1/s is within the tolerance ")) << r.err;
  std::vector<std::string> json = undamped;
  json.push_back("--json");
  const nlohmann::json j = nlohmann::json::parse(quadforce(json).out);
  EXPECT_FALSE(j.at("stable").get<bool>());
  EXPECT_EQ(j.at("stability"), "marginal");
  const double tol = j.at("stability_tolerance_per_s").get<double>();
  // The tolerance is derived, cond(V) n eps ||A||_F: far above the rounding of the axis pair,
  // far below any pole the loop has on purpose.
  EXPECT_GT(tol, 1e-12);
  EXPECT_LT(tol, 1e-8);
  bool found = false;
  for (const nlohmann::json& p : j.at("poles")) {
    if (std::abs(p.at("re_per_s").get<double>()) <= tol) found = true;
  }
  EXPECT_TRUE(found);
  EXPECT_FALSE(j.at("warnings").empty());
}

TEST_F(Analyze, ADefectiveMatrixIsWarnedAboutAndWidensTheTolerance) {
  // k_e = 900 N/m, k_p = 0, k_d = 60: z'' = -900 z - 60 z', a double pole at -30 1/s with one
  // eigenvector. Its computed poles are known only to about sqrt(eps) ||A||.
  const Result r = quadforce({"analyze", "paper-force", "--json", "--set",
                              "force_control.mode=none", "--set", "controller.altitude.ki=0",
                              "--set", "controller.altitude.kp=0", "--set",
                              "controller.altitude.kd=60", "--set",
                              "environment.surface.stiffness=900"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "quadforce: warning: the state matrix A is defective")) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j.at("eigenvector_condition").is_null());
  const double tol = j.at("stability_tolerance_per_s").get<double>();
  EXPECT_GT(tol, 1e-6);  // sqrt(eps) * 900.something
  EXPECT_LT(tol, 1e-4);
  EXPECT_EQ(j.at("stability"), "stable");  // -30 is far outside even that
  EXPECT_EQ(j.at("warnings").size(), 1u);
}

TEST_F(Analyze, ASoundLoopIsStableWithoutWarnings) {
  const Result r = quadforce({"analyze", "paper-force", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("stability"), "stable");
  EXPECT_TRUE(j.at("stable").get<bool>());
  EXPECT_EQ(j.at("sampled").at("stability"), "stable");
  EXPECT_TRUE(j.at("warnings").empty());
  // The slowest pole (-3.4e-3 1/s) is far outside the tolerance.
  EXPECT_LT(j.at("stability_tolerance_per_s").get<double>(), 1e-9);
  EXPECT_LT(j.at("sampled").at("tolerance").get<double>(), 1e-9);
}

}  // namespace
