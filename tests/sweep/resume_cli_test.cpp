// `quadforce sweep --resume` and the journal, run as a user would: a real sweep stopped by
// SIGTERM, SIGINT or SIGKILL mid-run, then resumed, gives byte for byte the files of an
// uninterrupted sweep; an interrupted sweep never replaces a complete one. The interruptions are
// not timed: the test waits until the journal has checkpointed rows, then signals.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <signal.h>
#include <sys/wait.h>

#include "support/command_fixture.hpp"
#include "support/text_assertions.hpp"
#include "sweep/sweep_cli_fixture.hpp"
#include "sweep/sweep_support.hpp"

namespace {

namespace fs = std::filesystem;
using quadforce::sweep_test::lines_of;
using quadforce::sweep_test::Result;
using quadforce::sweep_test::with;
using quadforce::testing_support::contains;
using quadforce::testing_support::names_in;
using quadforce::testing_support::read_file;
using quadforce::testing_support::write_file;

/// A sweep of a few seconds on two threads: enough runs that a signal lands mid-run.
const std::vector<std::string> kLong{"sweep",     "paper-force",
                                     "--set",     "duration=0.25",
                                     "--param",   "vehicle.mass=uniform:0.9:1.1",
                                     "--param",   "controller.derivative=error,measurement",
                                     "--samples", "2000",
                                     "--seed",    "5",
                                     "--threads", "2"};
constexpr std::size_t kLongRuns = 4000;

/// The rows checkpointed in DIR/sweep.partial.yaml (its `rows:`), 0 while there is none.
std::size_t checkpointed_rows(const fs::path& dir) {
  const std::string yaml = read_file(dir / "sweep.partial.yaml");
  std::smatch m;
  if (!std::regex_search(yaml, m, std::regex("\n  rows: ([0-9]+)\n"))) return 0;
  return std::stoul(m[1].str());
}

class SweepResume : public quadforce::sweep_test::SweepCli {
 protected:
  /// Starts `args`, waits until its journal in `out` has checkpointed rows, sends `signal` and
  /// waits for the process. Fails the test if the sweep ended before it could be signalled.
  Result interrupt(const std::vector<std::string>& args, const std::string& out, int signal) {
    const pid_t pid = start(args);
    int status = 0;
    // Not a timing: the loop only waits for the first checkpoint (a minute at most).
    for (int i = 0; i < 6000 && checkpointed_rows(path(out)) == 0; ++i) {
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        ADD_FAILURE() << "the sweep ended before its first checkpoint";
        return collect(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_EQ(::kill(pid, signal), 0);
    return wait(pid);
  }

  /// The complete files of the uninterrupted sweep kLong, in `out`.
  void run_uninterrupted(const std::string& out) {
    const Result r = run(with(kLong, {"--out", out}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  void expect_same_files(const std::string& a, const std::string& b) {
    EXPECT_EQ(names_in(path(a)), (std::set<std::string>{"results.csv", "sweep.yaml"}));
    EXPECT_EQ(names_in(path(b)), (std::set<std::string>{"results.csv", "sweep.yaml"}));
    const std::string csv = read_file(path(a) / "results.csv");
    EXPECT_EQ(lines_of(csv).size(), kLongRuns + 1);
    EXPECT_TRUE(csv == read_file(path(b) / "results.csv")) << "results.csv differ";
    EXPECT_EQ(read_file(path(a) / "sweep.yaml"), read_file(path(b) / "sweep.yaml"));
  }

  /// Resumes kLong in `out` and checks the run kept the `kept` rows of the journal.
  void resume(const std::string& out, std::size_t kept) {
    const Result r = run(with(kLong, {"--out", out, "--resume"}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, fmt_kept(kept, out))) << r.out;
  }

  static std::string fmt_kept(std::size_t kept, const std::string& out) {
    return "sweep paper-force: " + std::to_string(kLongRuns) + " runs (" + std::to_string(kept) +
           " kept from " + out + "/results.partial.csv, " + std::to_string(kLongRuns - kept) +
           " run now) on 2 threads in ";
  }
};

TEST_F(SweepResume, SigtermThenResumeGivesTheUninterruptedFiles) {
  const Result stopped = interrupt(with(kLong, {"--out", "out"}), "out", SIGTERM);
  ASSERT_EQ(stopped.exit_code, 143) << stopped.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      stopped.err, m,
      std::regex("quadforce: interrupted: ([0-9]+) of 4000 runs done \\(0 ok, 0 unstable, [0-9]+ no_contact, 0 diverged, 0 drifted, 0 "
                 "rejected\\); their rows are in out/results.partial.csv; continue with the same "
                 "command and --resume\n")))
      << stopped.err;
  const std::size_t done = std::stoul(m[1].str());
  ASSERT_GT(done, 0u);
  ASSERT_LT(done, kLongRuns);
  // Nothing claims to be the results: only the journal, which says it is not complete.
  EXPECT_EQ(names_in(path("out")),
            (std::set<std::string>{"results.partial.csv", "sweep.partial.yaml"}));
  EXPECT_EQ(checkpointed_rows(path("out")), done);
  EXPECT_TRUE(contains(read_file(path("out/sweep.partial.yaml")), "\n  complete: false\n"));
  EXPECT_EQ(lines_of(read_file(path("out/results.partial.csv"))).size(), done + 1);

  resume("out", done);
  run_uninterrupted("whole");
  expect_same_files("out", "whole");
  EXPECT_TRUE(contains(read_file(path("out/sweep.yaml")),
                       "\n  complete: true\n  rows: " + std::to_string(kLongRuns) + "\n"));
}

TEST_F(SweepResume, SigintThenResumeOfAShard) {
  const std::vector<std::string> shard{"--shard", "1/2", "--out", "s1"};
  const Result stopped = interrupt(with(kLong, shard), "s1", SIGINT);
  ASSERT_EQ(stopped.exit_code, 130) << stopped.err;
  const std::size_t done = checkpointed_rows(path("s1"));
  ASSERT_GT(done, 0u);
  const Result r = run(with(with(kLong, shard), {"--resume"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "shard 1/2: 2000 of 4000 runs (" + std::to_string(done) +
                                  " kept from s1/results.partial.csv"))
      << r.out;
  const Result whole = run(with(kLong, {"--shard", "1/2", "--out", "whole"}));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_EQ(read_file(path("s1/results.csv")), read_file(path("whole/results.csv")));
  EXPECT_EQ(read_file(path("s1/sweep.yaml")), read_file(path("whole/sweep.yaml")));
}

TEST_F(SweepResume, SigkillThenResumeKeepsTheCheckpointedRows) {
  const Result killed = interrupt(with(kLong, {"--out", "out"}), "out", SIGKILL);
  ASSERT_EQ(killed.exit_code, -1);  // killed: no exit status
  const std::size_t kept = checkpointed_rows(path("out"));
  ASSERT_GT(kept, 0u);
  // Rows written after the last checkpoint, and a line cut short, are not trusted.
  std::string journal = read_file(path("out/results.partial.csv"));
  ASSERT_GE(lines_of(journal).size(), kept + 1);
  journal += "99999,0.9,err";
  write_file(path("out/results.partial.csv"), journal);

  resume("out", kept);
  run_uninterrupted("whole");
  expect_same_files("out", "whole");
}

TEST_F(SweepResume, ResumeSpelledOtherwiseRunsTheJournalsSweep) {
  write_file(path("pf.yaml"),
             read_file(fs::path(QUADFORCE_SOURCE_DIR) / "scenarios/paper-force.yaml"));
  std::vector<std::string> first = kLong;
  first[1] = "pf.yaml";
  const Result stopped = interrupt(with(first, {"--out", "out"}), "out", SIGTERM);
  ASSERT_EQ(stopped.exit_code, 143) << stopped.err;
  std::vector<std::string> again = kLong;
  again[1] = path("pf.yaml").string();
  again[3] = "duration=0.250";
  const Result r = run(with(again, {"--out", "out", "--resume"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(run(with(first, {"--out", "whole"})).exit_code, 0);
  // The journal's spelling throughout: the files of the first command, uninterrupted.
  expect_same_files("out", "whole");
  EXPECT_TRUE(contains(read_file(path("out/sweep.yaml")), "  origin: \"pf.yaml\"\n"));
}

TEST_F(SweepResume, AnInterruptedSweepDoesNotReplaceACompleteOne) {
  const std::vector<std::string> small{"sweep", "paper-force", "--set", "duration=0.1", "--param",
                                       "vehicle.mass=1,2", "--out", "out"};
  ASSERT_EQ(run(small).exit_code, 0);
  const std::string csv = read_file(path("out/results.csv"));
  const std::string yaml = read_file(path("out/sweep.yaml"));
  EXPECT_TRUE(contains(yaml, "\nresults:"));
  EXPECT_TRUE(contains(yaml, "\n  complete: true\n  rows: 2\n  crc32: \""));

  const Result stopped = interrupt(with(kLong, {"--out", "out"}), "out", SIGTERM);
  ASSERT_EQ(stopped.exit_code, 143) << stopped.err;
  EXPECT_EQ(read_file(path("out/results.csv")), csv);
  EXPECT_EQ(read_file(path("out/sweep.yaml")), yaml);
  EXPECT_TRUE(fs::exists(path("out/results.partial.csv")));
  EXPECT_TRUE(contains(read_file(path("out/sweep.partial.yaml")), "\n  complete: false\n"));
}

TEST_F(SweepResume, ResumeChecksTheDefinitionAndStartsNoOtherSweep) {
  const Result stopped = interrupt(with(kLong, {"--out", "out"}), "out", SIGTERM);
  ASSERT_EQ(stopped.exit_code, 143) << stopped.err;
  const std::string journal = read_file(path("out/results.partial.csv"));
  const std::string partial_yaml = read_file(path("out/sweep.partial.yaml"));

  std::vector<std::string> other = with(kLong, {"--out", "out", "--resume"});
  other[other.size() - 6] = "6";  // --seed 6 instead of 5
  Result r = run(other);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "quadforce: error: --resume: out/sweep.partial.yaml is another "
                              "sweep: seed 6 instead of 5"))
      << r.err;
  r = run(with(kLong, {"--shard", "0/2", "--out", "out", "--resume"}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "out/sweep.partial.yaml is another sweep: shard 0/2 instead of none"))
      << r.err;
  // Without --resume the unfinished sweep is not thrown away either.
  r = run(with(kLong, {"--out", "out"}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "out: holds an unfinished sweep (out/sweep.partial.yaml, "))
      << r.err;
  EXPECT_TRUE(contains(r.err, "add --resume to continue it")) << r.err;
  EXPECT_EQ(read_file(path("out/results.partial.csv")), journal);
  EXPECT_EQ(read_file(path("out/sweep.partial.yaml")), partial_yaml);

  // A journal edited after its checkpoint is refused, not trusted.
  std::string edited = journal;
  const std::size_t row = edited.find("\n1,");
  ASSERT_NE(row, std::string::npos);
  edited[row + 3] = edited[row + 3] == '0' ? '1' : '0';
  write_file(path("out/results.partial.csv"), edited);
  r = run(with(kLong, {"--out", "out", "--resume"}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "out/results.partial.csv: its first")) << r.err;
  EXPECT_TRUE(contains(r.err, "do not match the CRC-32 in out/sweep.partial.yaml")) << r.err;
}

TEST_F(SweepResume, ResumeWithoutAJournalStartsAndOfACompleteSweepDoesNothing) {
  const std::vector<std::string> small{"sweep",   "paper-force",      "--set", "duration=0.1",
                                       "--param", "vehicle.mass=1,2", "--out", "out",
                                       "--resume"};
  Result r = run(small);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "sweep paper-force: 2 runs on ")) << r.out;
  const std::string csv = read_file(path("out/results.csv"));
  r = run(small);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out,
            "sweep paper-force: complete already in out (2 runs; results.csv matches its CRC-32 "
            "in sweep.yaml): nothing to run\n");
  EXPECT_EQ(read_file(path("out/results.csv")), csv);
  EXPECT_EQ(names_in(path("out")), (std::set<std::string>{"results.csv", "sweep.yaml"}));
}

// sweep-merge: the same sweep spelled differently merges; tampered rows and an output that is
// one of the inputs are refused.
class SweepMergeCli : public quadforce::sweep_test::SweepCli {
 protected:
  void SetUp() override {
    SweepCli::SetUp();
    write_file(path("pf.yaml"), read_file(fs::path(QUADFORCE_SOURCE_DIR) / "scenarios/paper-force.yaml"));
  }
  std::vector<std::string> sweep_of(const std::string& scenario, const std::string& dt) const {
    return {"sweep", scenario, "--set", "duration=0.2", "--set", "physics_dt=" + dt,
            "--param", "vehicle.mass=uniform:0.9:1.1", "--samples", "5", "--seed", "3"};
  }
  void shard(const std::string& scenario, const std::string& dt, int i) {
    const Result r = run(with(sweep_of(scenario, dt),
                              {"--shard", std::to_string(i) + "/3", "--out", "s" + std::to_string(i)}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
};

TEST_F(SweepMergeCli, ShardsOfOneSweepSpelledDifferentlyMerge) {
  shard("pf.yaml", "0.001", 0);
  shard("./pf.yaml", "0.0010", 1);
  shard(path("pf.yaml").string(), "1e-3", 2);
  const Result merged = run({"sweep-merge", "s2", "s1", "s0", "--out", "merged"});
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  ASSERT_EQ(run(with(sweep_of("pf.yaml", "0.001"), {"--out", "whole"})).exit_code, 0);
  EXPECT_EQ(read_file(path("merged/results.csv")), read_file(path("whole/results.csv")));
  // The merged sweep.yaml is shard 0's, with shard: null: the unsharded sweep's.
  EXPECT_EQ(read_file(path("merged/sweep.yaml")), read_file(path("whole/sweep.yaml")));
}

TEST_F(SweepMergeCli, AnotherSweepIsRefusedWithWhatDiffers) {
  shard("pf.yaml", "0.001", 0);
  shard("pf.yaml", "0.0005", 1);
  shard("pf.yaml", "0.001", 2);
  expect_failure({"sweep-merge", "s0", "s1", "s2", "--out", "out"},
                 {"s1: a different sweep from s0: the base scenario resolves to physics_dt: 0.0005 "
                  "instead of physics_dt: 0.001"});
  // The same resolved base from another text: a swept key's derived defaults could differ.
  std::string text = read_file(path("pf.yaml"));
  text.insert(0, "# a comment\n");
  write_file(path("other.yaml"), text);
  shard("other.yaml", "0.001", 1);
  expect_failure({"sweep-merge", "s0", "s1", "s2", "--out", "out"},
                 {"s1: a different sweep from s0: the base scenario's text differs at line 1"});
}

TEST_F(SweepMergeCli, TamperedRowsAreRefused) {
  for (int i = 0; i < 3; ++i) shard("pf.yaml", "0.001", i);
  std::string csv = read_file(path("s1/results.csv"));
  // A row's steps: its last digit comes before the empty diverged_time_s and the status.
  const std::size_t ok = csv.find(",,no_contact,");
  ASSERT_NE(ok, std::string::npos);
  csv[ok - 1] = csv[ok - 1] == '0' ? '1' : '0';
  write_file(path("s1/results.csv"), csv);
  expect_failure({"sweep-merge", "s0", "s1", "s2", "--out", "out"},
                 {"s1/results.csv: does not match the CRC-32 recorded in s1/sweep.yaml"});
}

TEST_F(SweepMergeCli, AnOutputThatIsAnInputIsRefused) {
  for (int i = 0; i < 3; ++i) shard("pf.yaml", "0.001", i);
  const std::string before = read_file(path("s1/results.csv"));
  for (const std::string& out : {std::string("s1"), std::string("./s1/"), path("s1").string()}) {
    const Result r = run({"sweep-merge", "s0", "s1", "s2", "--out", out});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_TRUE(contains(r.err, "--out " + out + ": is the shard directory s1 (an input of the "
                                "merge); choose another directory"))
        << r.err;
  }
  fs::create_directory_symlink(path("s1"), path("link"));
  EXPECT_EQ(run({"sweep-merge", "s0", "s1", "s2", "--out", "link"}).exit_code, 1);
  EXPECT_EQ(read_file(path("s1/results.csv")), before);
  EXPECT_EQ(names_in(path("s1")), (std::set<std::string>{"results.csv", "sweep.yaml"}));
}

TEST_F(SweepMergeCli, AnUnfinishedShardIsNamed) {
  for (int i = 0; i < 3; ++i) shard("pf.yaml", "0.001", i);
  fs::rename(path("s1/sweep.yaml"), path("s1/sweep.partial.yaml"));
  fs::rename(path("s1/results.csv"), path("s1/results.partial.csv"));
  expect_failure({"sweep-merge", "s0", "s1", "s2", "--out", "out"},
                 {"s1: an unfinished sweep (s1/sweep.partial.yaml, no sweep.yaml): continue it "
                  "with its command and --resume"});
}

}  // namespace
