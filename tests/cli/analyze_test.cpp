// `quadforce analyze`, run as a user would: the text report, --json, --set, and the errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/command_fixture.hpp"
#include "support/text_assertions.hpp"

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
  EXPECT_TRUE(contains(wall.err, "environment.surface.normal: the contact analysis is of a "
                                 "ceiling, normal [0, 0, -1]")) << wall.err;
  EXPECT_TRUE(contains(wall.err, "got [1, 0, 0]")) << wall.err;
  EXPECT_TRUE(wall.out.empty());
}

}  // namespace
