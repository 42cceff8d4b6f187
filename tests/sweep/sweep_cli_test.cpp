// `quadforce sweep` and `quadforce sweep-merge` run as a user would: files, exit codes,
// messages, no partial output on errors, Ctrl-C. Every test runs in a fresh temporary directory.
#include <gtest/gtest.h>

#include "support/command_fixture.hpp"
#include "support/text_assertions.hpp"
#include "sweep/sweep_cli_fixture.hpp"
#include "sweep/sweep_support.hpp"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using quadforce::sweep_test::lines_of;
using quadforce::testing_support::contains;

using quadforce::testing_support::names_in;
using quadforce::testing_support::read_file;
using quadforce::testing_support::write_file;
using quadforce::sweep_test::Result;
using quadforce::sweep_test::SweepCli;
using quadforce::sweep_test::with;

const std::vector<std::string> kSmall{"sweep",     "paper-force",
                                      "--set",     "duration=0.3",
                                      "--set",     "initial.position=[0, 0, 5.001]",
                                      "--param",   "vehicle.mass=0.9,1.1",
                                      "--param",   "environment.surface.stiffness=uniform:500:5000",
                                      "--samples", "3",
                                      "--seed",    "11"};

TEST_F(SweepCli, WritesResultsAndSweepFile) {
  const Result r = run(with(kSmall, {"--out", "out"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::regex_search(
      r.out, std::regex("^sweep paper-force: 6 runs on [0-9]+ threads? in [0-9.]+ s \\([0-9.]+ "
                        "runs/s\\): 6 ok, 0 unstable, 0 no_contact, 0 diverged, 0 drifted, 0 rejected\nwrote out/results.csv, "
                        "sweep.yaml\n$")))
      << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;  // no progress line when stderr is not a terminal
  EXPECT_EQ(names_in(path("out")), (std::set<std::string>{"results.csv", "sweep.yaml"}));
  const std::vector<std::string> lines = lines_of(read_file(path("out/results.csv")));
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_TRUE(quadforce::testing_support::starts_with(
      lines[0], "run,vehicle.mass,environment.surface.stiffness,contact_time_s,"));
  for (std::size_t r2 = 1; r2 < 7; ++r2) {
    EXPECT_TRUE(quadforce::testing_support::starts_with(
        lines[r2], std::to_string(r2 - 1) + (r2 <= 3 ? ",0.9," : ",1.1,")));
    EXPECT_TRUE(contains(lines[r2], ",300,,ok,"));  // steps, no divergence, status
  }
  EXPECT_TRUE(contains(read_file(path("out/sweep.yaml")), "seed: 11\n"));
}

TEST_F(SweepCli, ThreadCountDoesNotChangeTheResults) {
  ASSERT_EQ(run(with(kSmall, {"--threads", "1", "--out", "one"})).exit_code, 0);
  ASSERT_EQ(run(with(kSmall, {"--threads", "2", "--out", "two"})).exit_code, 0);
  EXPECT_EQ(read_file(path("one/results.csv")), read_file(path("two/results.csv")));
  EXPECT_EQ(read_file(path("one/sweep.yaml")), read_file(path("two/sweep.yaml")));
}

TEST_F(SweepCli, TheSweepFileRepeatsTheSweep) {
  ASSERT_EQ(run(with(kSmall, {"--out", "first"})).exit_code, 0);
  const Result again = run({"sweep", "first/sweep.yaml", "--threads", "2", "--out", "second"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(read_file(path("first/results.csv")), read_file(path("second/results.csv")));
  EXPECT_EQ(read_file(path("first/sweep.yaml")), read_file(path("second/sweep.yaml")));
  // The sweep file is resolved: it cannot be changed on the command line.
  for (const std::vector<std::string>& extra : {std::vector<std::string>{"--set", "duration=1"},
                                                {"--param", "gravity=9,10"},
                                                {"--samples", "2"},
                                                {"--seed", "3"}}) {
    expect_failure(with({"sweep", "first/sweep.yaml", "--out", "out"}, extra),
                   {"first/sweep.yaml is a sweep file, resolved already: --param, --set, --samples "
                    "and --seed cannot change it"});
  }
  // A mistake in it names the file and the line.
  std::string yaml = read_file(path("first/sweep.yaml"));
  yaml.replace(yaml.find("seed: 11"), 8, "sead: 11");
  write_file(path("edited.yaml"), yaml);
  expect_failure({"sweep", "edited.yaml", "--out", "out"},
                 {"edited.yaml:",
                  ": sead: unknown key 'sead'; the keys here are: sweep_version, "
                  "params, samples, seed, shard, results, scenario, base"});
}

TEST_F(SweepCli, DefaultOutputDirectory) {
  const Result r =
      run({"sweep", "paper-altitude", "--set", "duration=0.1", "--param", "vehicle.mass=1,2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(path("runs/sweep-paper-altitude/results.csv")));
  EXPECT_TRUE(fs::exists(path("runs/sweep-paper-altitude/sweep.yaml")));
}

TEST_F(SweepCli, DivergedRunsAreRowsNotErrors) {
  const Result r =
      run({"sweep", "paper-force", "--set", "duration=0.5", "--set", "initial.attitude=[0.01,0,0]",
           "--param", "control_dt=0.001,0.01", "--out", "out"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The stable run is 0.5 s of the climb toward the ceiling at 5 m: a force task without contact.
  EXPECT_TRUE(contains(r.out, ": 0 ok, 0 unstable, 1 no_contact, 1 diverged, 0 drifted, 0 rejected\n"));
  const std::vector<std::string> lines = lines_of(read_file(path("out/results.csv")));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_TRUE(contains(lines[1], ",no_contact,"));
  EXPECT_TRUE(contains(lines[2], ",diverged,\"simulation diverged at t = "));
}

TEST_F(SweepCli, AllowRejectedMakesRefusedRunsRows) {
  const Result r =
      run({"sweep", "paper-force", "--set", "duration=0.5", "--set", "initial.attitude=[0.01,0,0]",
           "--param", "control_dt=0.001,0.01", "--param", "vehicle.mass=-1,1", "--out", "out",
           "--allow-rejected"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, ": 0 ok, 0 unstable, 1 no_contact, 1 diverged, 0 drifted, 2 rejected\n"));
  EXPECT_TRUE(contains(r.err, "quadforce: note: --set vehicle.mass=-1: vehicle.mass: expected a "
                              "number in (0, "));
  EXPECT_TRUE(contains(r.err, "2 of the 4 runs checked are refused): they are rejected rows "
                              "(--allow-rejected)\n"));
  const std::vector<std::string> lines = lines_of(read_file(path("out/results.csv")));
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_TRUE(contains(lines[1], ",rejected,\"--set vehicle.mass=-1: vehicle.mass: expected"));
  EXPECT_TRUE(contains(lines[3], ",rejected,\""));
  EXPECT_TRUE(contains(lines[2], ",no_contact,"));
  EXPECT_TRUE(contains(lines[4], ",diverged,\"simulation diverged at t = "));
}

TEST_F(SweepCli, EveryRunIsCheckedBeforeTheFirstRuns) {
  // A value `run` would refuse stops the sweep before any run, with validate's message (the
  // key, where its value came from, what was expected), the first such run and the count.
  expect_failure({"sweep", "paper-force", "--set", "duration=0.5", "--param",
                  "control_dt=0.001,0.01", "--param", "vehicle.mass=-1,1", "--out", "out"},
                 {"quadforce: error: --set vehicle.mass=-1: vehicle.mass: expected a number in (0, ",
                  "(run 0: control_dt=0.001, vehicle.mass=-1; 2 of the 4 runs checked are refused): "
                  "nothing was run (--allow-rejected makes them rows)"});
  // The loader's limits too, from lists, ranges and draws alike (a count that overflowed made
  // such a sweep run without end).
  expect_failure({"sweep", "paper-force", "--param", "duration=0.01,1e20", "--param",
                  "physics_dt=0.001,1e-9", "--out", "out"},
                 {"--set physics_dt=1e-09: physics_dt: expected a number in [1e-06, 1]",
                  "(run 1: duration=0.01, physics_dt=1e-09; 3 of the 4 runs"});
  // The controller's own checks (here the hybrid mode's relation between two keys), which on
  // main only the run itself made.
  expect_failure({"sweep", "force-robust", "--set", "duration=0.1", "--param",
                  "force_control.hybrid.contact_speed=0.01,0.9", "--out", "out"},
                 {"--set force_control.hybrid.contact_speed=0.9: "
                  "force_control.hybrid.contact_speed: expected at most "
                  "force_control.hybrid.approach_speed (m/s)",
                  "approach_speed = 0.5 m/s, got 0.9 m/s", "(run 1: "});
  // The same limit on the base scenario stops the sweep before any run.
  expect_failure({"sweep", "paper-force", "--set", "duration=1e20", "--param", "vehicle.mass=1,2",
                  "--out", "out"},
                 {"--set duration=1e20: duration: expected at most 10000000000 physics steps"});
}

TEST_F(SweepCli, ErrorsWriteNothing) {
  const std::vector<std::string> base{"sweep",        "paper-force", "--set",
                                      "duration=0.1", "--out",       "out"};
  expect_failure(with(base, {"--param", "vehicle.mas=1,2"}),
                 {"--param vehicle.mas=1,2: vehicle.mas: unknown key 'mas'"});
  expect_failure(with(base, {"--param", "vehicle.mass=1:2"}),
                 {"--param vehicle.mass=1:2: expected a range start:stop:count"});
  expect_failure(with(base, {"--param", "vehicle.mass"}),
                 {"--param vehicle.mass: expected key.path=SPEC"});
  expect_failure(with(base, {"--param", "vehicle.mass=1,2", "--samples", "3"}),
                 {"--samples 3: only with a random param"});
  expect_failure(with(base, {"--param", "vehicle.mass=uniform:1:2", "--samples", "0"}),
                 {"--samples 0: expected a whole number from 1"});
  expect_failure(with(base, {"--param", "vehicle.mass=1,2", "--threads", "0"}),
                 {"--threads 0: expected a whole number from 1 to 4096"});
  expect_failure(with(base, {"--param", "vehicle.mass=1,2", "--shard", "2/2"}),
                 {"--shard 2/2: expected i/N with whole numbers 0 <= i < N"});
  expect_failure(with(base, {"--param", "vehicle.mass=uniform:1:2", "--seed", "x"}),
                 {"--seed x: expected a whole number"});
  expect_failure(with(base, {}), {"a sweep needs at least one --param"});
  expect_failure(with(base, {"--param", "vehicle.mass=1,2", "--set", "gravity=-1"}),
                 {"--set gravity=-1: gravity: expected a number >= 0"});
  expect_failure({"sweep", "paper-forse", "--param", "vehicle.mass=1,2", "--out", "out"},
                 {"paper-forse: no such file and no built-in scenario of that name"});
  write_file(path("taken"), "x");
  const Result taken = run(with({"sweep", "paper-force", "--set", "duration=0.1", "--param",
                                 "vehicle.mass=1,2", "--out", "taken"},
                                {}));
  EXPECT_EQ(taken.exit_code, 1);
  EXPECT_TRUE(contains(taken.err, "taken: exists and is not a directory"));
  EXPECT_EQ(read_file(path("taken")), "x");
}

TEST_F(SweepCli, SweepFilesHaveTheScenarioFilesLimits) {
  // A sweep file read back is bounded like a scenario file: one document, and its errors name
  // the file and the line. A damaged sweep file is named as such, not as a missing --param.
  ASSERT_EQ(run(with(kSmall, {"--out", "first"})).exit_code, 0);
  const std::string sweep_file = read_file(path("first/sweep.yaml"));
  write_file(path("two.yaml"), sweep_file + "---\nname: other\n");
  const Result two = run({"sweep", path("two.yaml"), "--out", "again"});
  EXPECT_EQ(two.exit_code, 1);
  EXPECT_TRUE(contains(two.err, "two.yaml:")) << two.err;
  EXPECT_TRUE(contains(two.err, "a second YAML document")) << two.err;
  EXPECT_FALSE(fs::exists(path("again")));
  write_file(path("deep.yaml"), std::string(40, '[') + std::string(40, ']') + "\n");
  const Result deep = run({"sweep", path("deep.yaml"), "--out", "again"});
  EXPECT_EQ(deep.exit_code, 1);
  EXPECT_TRUE(contains(deep.err, "nested more than 32 levels deep")) << deep.err;
  EXPECT_FALSE(contains(deep.err, "--param")) << deep.err;
  EXPECT_FALSE(fs::exists(path("again")));
}

TEST_F(SweepCli, ShardsMergeIntoTheWholeSweep) {
  ASSERT_EQ(run(with(kSmall, {"--out", "whole"})).exit_code, 0);
  for (int i = 0; i < 3; ++i) {
    const std::string n = std::to_string(i);
    const Result r = run(with(kSmall, {"--shard", n + "/3", "--out", "shard-" + n}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "sweep paper-force, shard " + n + "/3: 2 of 6 runs on "));
  }
  const Result merged = run({"sweep-merge", "shard-2", "shard-0", "shard-1", "--out", "merged"});
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_EQ(merged.out,
            "merged 3 shards of the sweep of paper-force: 6 runs\n"
            "wrote merged/results.csv, sweep.yaml\n");
  EXPECT_EQ(read_file(path("merged/results.csv")), read_file(path("whole/results.csv")));
  EXPECT_EQ(read_file(path("merged/sweep.yaml")), read_file(path("whole/sweep.yaml")));

  // A whole sweep.yaml can be run in shards too.
  const Result part = run({"sweep", "whole/sweep.yaml", "--shard", "1/3", "--out", "again-1"});
  ASSERT_EQ(part.exit_code, 0) << part.err;
  EXPECT_EQ(read_file(path("again-1/results.csv")), read_file(path("shard-1/results.csv")));
  expect_failure({"sweep", "shard-1/sweep.yaml", "--shard", "0/2", "--out", "out"},
                 {"--shard 0/2: shard-1/sweep.yaml is shard 1/3 of a sweep already"});

  // Merge errors name the directory and write nothing.
  expect_failure({"sweep-merge", "shard-0", "shard-2", "--out", "out"},
                 {"missing shard 1/3 of the sweep of paper-force"});
  expect_failure({"sweep-merge", "shard-0", "shard-1", "shard-1", "shard-2", "--out", "out"},
                 {"shard-1: shard 1/3 is given twice (also shard-1)"});
  ASSERT_EQ(run({"sweep", "paper-force", "--set", "duration=0.1", "--param", "vehicle.mass=1,2,3",
                 "--shard", "1/3", "--out", "other"})
                .exit_code,
            0);
  expect_failure(
      {"sweep-merge", "shard-0", "other", "shard-2", "--out", "out"},
      {"other: a different sweep from shard-0: params --param vehicle.mass=1,2,3 instead of"});
  expect_failure({"sweep-merge", "shard-0", "nowhere", "--out", "out"},
                 {"nowhere: no such directory"});
  fs::create_directory(path("empty"));
  expect_failure({"sweep-merge", "empty", "--out", "out"},
                 {"empty/sweep.yaml: cannot read the sweep file: No such file or directory (not the "
                  "output of a sweep?)"});
  EXPECT_NE(run({"sweep-merge", "shard-0"}).exit_code, 0);  // --out is required
}

TEST_F(SweepCli, InterruptKeepsTheFinishedRowsInTheJournal) {
  // Many short runs; SIGINT once the journal has checkpointed rows (the handler is installed
  // before the journal is begun): the runs in progress finish, their rows are in the journal
  // (not in results.csv: the sweep is not complete), and the exit status is 128 + SIGINT.
  // 10^5 runs: each is loaded and checked before the first starts (some 160 us of a core per
  // run in the release build), so the wait below covers that check too.
  const pid_t pid = start({"sweep", "paper-force", "--set", "duration=0.02", "--param",
                           "vehicle.mass=uniform:0.9:1.1", "--samples", "100000", "--threads", "2",
                           "--out", "out"});
  const auto started = [&] {
    const std::string record = read_file(path("out/sweep.partial.yaml"));
    return !record.empty() && !contains(record, "\n  rows: 0\n");
  };
  for (int i = 0; i < 60000 && !started(); ++i) {  // ten minutes at most: not a timing
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  const Result r = wait(pid);
  EXPECT_EQ(r.exit_code, 130) << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.err, m,
                                std::regex("quadforce: interrupted: ([0-9]+) of 100000 "
                                           "runs done \\(0 ok, 0 unstable, ([0-9]+) no_contact, 0 diverged, 0 drifted, 0 "
                                           "rejected\\); their rows are in "
                                           "out/results.partial.csv; continue with the same "
                                           "command and --resume\n")))
      << r.err;
  const std::size_t done = std::stoul(m[1].str());
  EXPECT_LT(done, 100000u);
  EXPECT_EQ(names_in(path("out")),
            (std::set<std::string>{"results.partial.csv", "sweep.partial.yaml"}));
  const std::vector<std::string> lines = lines_of(read_file(path("out/results.partial.csv")));
  ASSERT_EQ(lines.size(), done + 1);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    ASSERT_TRUE(quadforce::testing_support::starts_with(lines[i], std::to_string(i - 1) + ","));
  }
  const std::string record = read_file(path("out/sweep.partial.yaml"));
  EXPECT_TRUE(contains(record, "samples: 100000\n"));
  EXPECT_TRUE(contains(record, "\n  complete: false\n  rows: " + std::to_string(done) + "\n"));
}

TEST_F(SweepCli, Help) {
  const Result top = run({"--help"});
  EXPECT_TRUE(contains(top.out, "sweep"));
  EXPECT_TRUE(contains(top.out, "sweep-merge"));
  const Result sweep = run({"sweep", "--help"});
  EXPECT_EQ(sweep.exit_code, 0);
  for (const char* o : {"--param", "--set", "--samples", "--threads", "--seed", "--shard", "--out",
                        "--resume", "uniform:lo:hi", "docs/sweeps.md"}) {
    EXPECT_TRUE(contains(sweep.out, o));
  }
  const Result merge = run({"sweep-merge", "--help"});
  EXPECT_EQ(merge.exit_code, 0);
  EXPECT_TRUE(contains(merge.out, "--out"));
}

}  // namespace
