// `quadforce export RUN_DIR --format mcap` and `quadforce view RUN_DIR`, the two commands that
// make one file of a finished run, and `run --log mcap,view`, which writes the same files with
// the run, as a user runs them: the file written into the run directory and listed in its
// manifest, --out elsewhere, and errors that leave nothing behind.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/command_fixture.hpp"
#include "support/manifest_names.hpp"

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace {

using quadforce::testing_support::CommandResult;
using quadforce::testing_support::manifest_names;
using quadforce::testing_support::read_file;
using quadforce::testing_support::TempDirTest;
namespace fs = std::filesystem;

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

class ExportCommand : public TempDirTest {
 protected:
  void make_run(const std::string& dir, const std::string& trajectory) {
    const CommandResult r = command(QUADFORCE_CLI, {"run", "paper-force", "--set", "duration=0.5",
                                                    "--trajectory", trajectory, "--out", dir});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
};

TEST_F(ExportCommand, WritesRunMcapIntoTheRunDirectoryAndItsManifest) {
  make_run("run", "csv");
  const CommandResult r = command(QUADFORCE_CLI, {"export", "run", "--format", "mcap"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // 0.5 s at the 1 ms output step: 501 samples; scenes every 20 ms: 0.5 / 0.02 + 1 = 26.
  EXPECT_NE(r.out.find("/tf 501, /signals 501, /vehicle 26, /scene 26 messages"), std::string::npos)
      << r.out;
  const std::string mcap = read_file(dir_ / "run" / "run.mcap");
  ASSERT_GE(mcap.size(), 16u);
  EXPECT_EQ(mcap.substr(0, 8), std::string("\x89MCAP0\r\n", 8));
  const std::vector<std::string> listed = manifest_names(dir_ / "run");
  EXPECT_NE(std::find(listed.begin(), listed.end(), "run.mcap"), listed.end());
  EXPECT_NE(std::find(listed.begin(), listed.end(), "trajectory.csv"), listed.end());
}

TEST_F(ExportCommand, OutElsewhereLeavesOnlyTheFile) {
  make_run("run", "npy");
  fs::create_directory(dir_ / "logs");
  const CommandResult r =
      command(QUADFORCE_CLI, {"export", "run", "--format", "mcap", "--out", "logs/pf.mcap"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(entries(dir_ / "logs"), std::vector<std::string>{"pf.mcap"});
}

TEST_F(ExportCommand, ErrorsNameTheCauseAndWriteNothing) {
  make_run("run", "none");
  const std::vector<std::string> before = entries(dir_ / "run");
  CommandResult r = command(QUADFORCE_CLI, {"export", "run", "--format", "mcap"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("run: its manifest lists neither trajectory.npy nor trajectory.csv"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(entries(dir_ / "run"), before);
  r = command(QUADFORCE_CLI, {"export", "run", "--format", "mcap", "--out", "x.mcap"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_FALSE(fs::exists(dir_ / "x.mcap"));
  r = command(QUADFORCE_CLI, {"export", "run", "--format", "rosbag"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--format: rosbag not in {mcap}"), std::string::npos) << r.err;
}

using ViewCommand = ExportCommand;

TEST_F(ViewCommand, WritesViewHtmlIntoTheRunDirectoryAndItsManifest) {
  make_run("run", "csv");
  const CommandResult r = command(QUADFORCE_CLI, {"view", "run"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // 0.5 s at the 1 ms output step: 501 samples; the replay at 250 Hz: every 4 ms, 126.
  EXPECT_NE(r.out.find("126 replay samples, 501 plot samples"), std::string::npos) << r.out;
  const std::string html = read_file(dir_ / "run" / "view.html");
  EXPECT_EQ(html.substr(0, 15), "<!DOCTYPE html>");
  EXPECT_NE(html.find("<title>quadforce view: paper-force</title>"), std::string::npos);
  const std::vector<std::string> listed = manifest_names(dir_ / "run");
  EXPECT_NE(std::find(listed.begin(), listed.end(), "view.html"), listed.end());
  EXPECT_NE(std::find(listed.begin(), listed.end(), "trajectory.csv"), listed.end());
}

TEST_F(ViewCommand, TheSameFromTrajectoryNpyAndCsv) {
  make_run("csv", "csv");
  make_run("npy", "npy");
  ASSERT_EQ(command(QUADFORCE_CLI, {"view", "csv", "--out", "a.html"}).exit_code, 0);
  ASSERT_EQ(command(QUADFORCE_CLI, {"view", "npy", "--out", "b.html"}).exit_code, 0);
  EXPECT_EQ(read_file(dir_ / "a.html"), read_file(dir_ / "b.html"));
}

TEST_F(ViewCommand, ErrorsNameTheCauseAndWriteNothing) {
  make_run("run", "none");
  const std::vector<std::string> before = entries(dir_ / "run");
  CommandResult r = command(QUADFORCE_CLI, {"view", "run"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("run: its manifest lists neither trajectory.npy nor trajectory.csv"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(entries(dir_ / "run"), before);
  r = command(QUADFORCE_CLI, {"view", "run", "--out", "x.html"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_FALSE(fs::exists(dir_ / "x.html"));
  for (const char* rate : {"0", "-5", "nan", "inf", "fast"}) {
    make_run("ok", "csv");
    r = command(QUADFORCE_CLI, {"view", "ok", "--replay-rate-hz", rate});
    EXPECT_NE(r.exit_code, 0) << rate;
    EXPECT_NE(r.err.find(std::string("--replay-rate-hz: expected a positive number of Hz, found ") +
                         rate),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "ok" / "view.html"));
  }
}

using RunLog = ExportCommand;

TEST_F(RunLog, WritesWhatExportAndViewWriteAndLeavesTheTrajectoryAlone) {
  const CommandResult r = command(QUADFORCE_CLI, {"run", "paper-force", "--set", "duration=0.5",
                                                  "--log", "mcap,view", "--out", "logged"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("trajectory.csv, summary.json, scenario.yaml, run.mcap, view.html"),
            std::string::npos)
      << r.out;
  make_run("plain", "csv");
  EXPECT_EQ(read_file(dir_ / "logged" / "trajectory.csv"), read_file(dir_ / "plain" / "trajectory.csv"));
  ASSERT_EQ(command(QUADFORCE_CLI, {"export", "plain", "--format", "mcap"}).exit_code, 0);
  ASSERT_EQ(command(QUADFORCE_CLI, {"view", "plain"}).exit_code, 0);
  EXPECT_EQ(read_file(dir_ / "logged" / "run.mcap"), read_file(dir_ / "plain" / "run.mcap"));
  EXPECT_EQ(read_file(dir_ / "logged" / "view.html"), read_file(dir_ / "plain" / "view.html"));
  const std::vector<std::string> listed = manifest_names(dir_ / "logged");
  EXPECT_NE(std::find(listed.begin(), listed.end(), "run.mcap"), listed.end());
  EXPECT_NE(std::find(listed.begin(), listed.end(), "view.html"), listed.end());
}

TEST_F(RunLog, WorksWithoutATrajectoryFileAndARerunRemovesLogsItDoesNotWrite) {
  CommandResult r = command(QUADFORCE_CLI, {"run", "paper-force", "--set", "duration=0.5",
                                            "--trajectory", "none", "--log", "view", "--out", "run"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(entries(dir_ / "run"), (std::vector<std::string>{".quadforce-manifest.json",
                                                             "scenario.yaml", "summary.json",
                                                             "view.html"}));
  // A rerun without --log: the old page would show the old run.
  make_run("run", "csv");
  EXPECT_EQ(entries(dir_ / "run"), (std::vector<std::string>{".quadforce-manifest.json",
                                                             "scenario.yaml", "summary.json",
                                                             "trajectory.csv"}));
}

TEST_F(RunLog, RefusesAnUnknownLogBeforeRunning) {
  const CommandResult r = command(QUADFORCE_CLI, {"run", "paper-force", "--log", "mcap,rosbag",
                                                  "--out", "run"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--log: rosbag not in {mcap,view}"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "run"));
}

}  // namespace
