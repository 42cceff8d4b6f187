// The output directory of `quadforce run` and `replay`, as a user meets it: a bad --out fails
// before the simulation (nothing printed, nothing written), odd but valid places work (a
// trailing slash, a mount point), and concurrent runs into one directory end with one complete
// run or a clear failure, never a success over missing files.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/command_fixture.hpp"
#include "support/filesystems.hpp"
#include "support/text_assertions.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <csignal>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using quadforce::testing_support::contains;
using quadforce::testing_support::names_in;
using quadforce::testing_support::read_file;
using quadforce::testing_support::shell_quoted;
using quadforce::testing_support::TmpfsMount;
using quadforce::testing_support::write_file;
using Result = quadforce::testing_support::CommandResult;

const std::set<std::string> kRunFiles{"scenario.yaml", "summary.json", "trajectory.csv"};

std::size_t lines_in(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

class OutputDirCli : public quadforce::testing_support::TempDirTest {
 protected:
  Result run(const std::vector<std::string>& args) const { return command(QUADFORCE_CLI, args); }

  /// Starts quadforce with `args` in the test's directory, its output discarded; its pid.
  pid_t start(const std::vector<std::string>& args) const {
    std::vector<std::string> words{QUADFORCE_CLI};
    words.insert(words.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int null = ::open("/dev/null", O_WRONLY);
      if (::chdir(dir_.c_str()) != 0 || null < 0) ::_exit(127);
      ::dup2(null, 1);
      ::dup2(null, 2);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    return pid;
  }

  /// Waits until a run has claimed `dir` (its staging directory exists: the lock is taken and
  /// names the holder); false if the process `pid` ended first (then reaped).
  static bool wait_for_claim(const fs::path& dir, pid_t pid) {
    for (;;) {
      std::error_code ec;
      for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
        if (e.path().filename().string().rfind(".quadforce-staging-", 0) == 0) return true;
      }
      int status = 0;
      if (::waitpid(pid, &status, WNOHANG) != 0) return false;
      ::usleep(2000);
    }
  }

  /// The signal that ended process `pid` (0 if it exited).
  static int end_signal(pid_t pid) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  }

  /// A failure found before simulating: exit 1, the cause on stderr, no metrics printed.
  static void expect_early_failure(const Result& r, const std::vector<std::string>& causes) {
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_TRUE(contains(r.err, "quadforce: error: "));
    for (const std::string& c : causes) EXPECT_TRUE(contains(r.err, c));
    EXPECT_EQ(r.out, "") << "the simulation ran before the output directory was checked";
  }
};

TEST_F(OutputDirCli, AFileInTheWayFailsBeforeSimulating) {
  write_file(path("taken"), "x");
  expect_early_failure(run({"run", "paper-force", "--out", "taken"}),
                       {"taken: exists and is not a directory"});
  expect_early_failure(run({"run", "paper-force", "--out", "taken/sub"}),
                       {"taken: exists and is not a directory"});
  EXPECT_EQ(read_file(path("taken")), "x");
  write_file(path("rotors.csv"), "t,F_F,F_B,F_R,F_L\n0,2.5,2.5,2.5,2.5\n");
  expect_early_failure(run({"replay", "--inputs", "rotors.csv", "--out", "taken"}),
                       {"taken: exists and is not a directory"});
}

TEST_F(OutputDirCli, ALongNameFailsBeforeSimulating) {
  expect_early_failure(run({"run", "paper-force", "--out", "runs/" + std::string(256, 'x')}),
                       {"256 bytes, over the limit of 255"});
  EXPECT_FALSE(fs::exists(path("runs")));  // nothing created, not even the parent
}

TEST_F(OutputDirCli, AReadOnlyFileSystemFailsBeforeSimulating) {
  const TmpfsMount mount(path("ro"), /*read_only=*/true);
  if (!mount.mounted()) GTEST_SKIP() << mount.error();
  expect_early_failure(run({"run", "paper-force", "--out", "ro"}),
                       {"ro: cannot write into this directory: ", "Read-only file system"});
  expect_early_failure(run({"run", "paper-force", "--out", "ro/new"}),
                       {"ro/new: cannot create: ", "Read-only file system"});
}

TEST_F(OutputDirCli, TrailingSlash) {
  const Result r = run({"run", "paper-force", "--set", "duration=2", "--out", "new/"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "wrote new/trajectory.csv, summary.json, scenario.yaml\n"));
  EXPECT_EQ(names_in(path("new")), kRunFiles);
  EXPECT_EQ(lines_in(read_file(path("new/trajectory.csv"))), 2002u);
}

TEST_F(OutputDirCli, IntoAMountPoint) {
  const TmpfsMount mount(path("mnt"));
  if (!mount.mounted()) GTEST_SKIP() << mount.error();
  const Result r = run({"run", "paper-force", "--set", "duration=2", "--out", "mnt"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(names_in(path("mnt")), kRunFiles);
}

TEST_F(OutputDirCli, UsersPartialDirectoryIsKept) {
  fs::create_directories(path("out.partial"));
  write_file(path("out.partial/notes.txt"), "mine");
  const Result r = run({"run", "paper-force", "--set", "duration=2", "--out", "out"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(path("out.partial/notes.txt")), "mine");
}

TEST_F(OutputDirCli, ConcurrentRunsIntoOneDirectory) {
  const std::string q = shell_quoted(QUADFORCE_CLI);
  for (int round = 0; round < 20; ++round) {
    const std::string out = "shared-" + std::to_string(round);
    // Both start together; each writes its stdout, stderr and exit status to files.
    const auto one = [&](const std::string& n) {
      return "{ " + q + " run paper-force --set duration=2 --out " + out + " >out" + n +
             " 2>err" + n + "; echo $? >rc" + n + "; } &";
    };
    const std::string line =
        "cd " + shell_quoted(dir_.string()) + " && { " + one("0") + " " + one("1") + " wait; }";
    ASSERT_EQ(std::system(line.c_str()), 0);
    int successes = 0;
    for (int k = 0; k < 2; ++k) {
      const std::string n = std::to_string(k);
      const std::string rc = read_file(path("rc" + n));
      const std::string err = read_file(path("err" + n));
      const std::string stdout_text = read_file(path("out" + n));
      if (rc == "0\n") {
        ++successes;
        EXPECT_TRUE(contains(stdout_text, "wrote " + out + "/trajectory.csv")) << round;
      } else {
        EXPECT_EQ(rc, "1\n") << "round " << round << ": " << err;
        EXPECT_TRUE(contains(err, "quadforce: error: " + out +
                                      ": another quadforce process is writing into it"))
            << "round " << round;
        EXPECT_EQ(stdout_text, "") << "round " << round << ": it failed after simulating";
      }
    }
    ASSERT_GE(successes, 1) << "round " << round;
    // The successes' files are all there, complete, with nothing of the staging left.
    EXPECT_EQ(names_in(path(out)), kRunFiles) << "round " << round;
    EXPECT_EQ(lines_in(read_file(path(out + "/trajectory.csv"))), 2002u) << "round " << round;
    EXPECT_TRUE(nlohmann::json::accept(read_file(path(out + "/summary.json"))))
        << "round " << round;
  }
}

TEST_F(OutputDirCli, PlotIntoAFileFailsBeforePythonStarts) {
  // The interpreter leaves a mark when it starts.
  const fs::path wrapper = path("python-wrapper");
  write_file(wrapper, "#!/bin/sh\ntouch " + shell_quoted(path("python-started").string()) +
                          "\nexec /usr/bin/python3 \"$@\"\n");
  fs::permissions(wrapper, fs::perms::owner_all);
  write_file(path("taken"), "x");
  const Result r = command(QUADFORCE_CLI, {"plot", "run", "--out", "taken"},
                           {"QUADFORCE_PYTHON=" + wrapper.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "quadforce: error: taken: exists and is not a directory")) << r.err;
  EXPECT_FALSE(fs::exists(path("python-started"))) << "Python ran before --out was checked";
}

TEST_F(OutputDirCli, PlotIntoAMountPoint) {
  const TmpfsMount mount(path("mnt"));
  if (!mount.mounted()) GTEST_SKIP() << mount.error();
  // 21 s: the yaw turn starts at 20 s, so all four figures are drawn (none is skipped).
  const Result made = run({"run", "paper-force", "--set", "duration=21", "--set",
                           "output.dt=0.01", "--out", "run"});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const Result r = run({"plot", "run", "--out", "mnt"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "wrote mnt/fig6c_yaw.svg\n"));
  EXPECT_EQ(names_in(path("mnt")).size(), 8u);
  const nlohmann::json manifest =
      nlohmann::json::parse(read_file(path("mnt/.quadforce-manifest.json")));
  EXPECT_EQ(manifest.at("files").size(), 8u);
}

// A run long enough to be stopped while it simulates (an hour of flight, no trajectory kept).
const std::vector<std::string> kLongRun{"run", "paper-force", "--set", "duration=3600",
                                        "--trajectory", "none", "--out"};

std::vector<std::string> long_run_into(const std::string& dir) {
  std::vector<std::string> args = kLongRun;
  args.push_back(dir);
  return args;
}

TEST_F(OutputDirCli, AnInterruptedRunLeavesNothing) {
  fs::create_directories(path("kept"));
  for (const int signal : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(signal);
    const pid_t created = start(long_run_into("new/run"));
    ASSERT_TRUE(wait_for_claim(path("new/run"), created));
    ::kill(created, signal);
    EXPECT_EQ(end_signal(created), signal);  // it still ends by the signal
    EXPECT_FALSE(fs::exists(path("new"))) << "the directories it created are left";

    const pid_t existing = start(long_run_into("kept"));
    ASSERT_TRUE(wait_for_claim(path("kept"), existing));
    ::kill(existing, signal);
    EXPECT_EQ(end_signal(existing), signal);
    EXPECT_EQ(names_in(path("kept")), std::set<std::string>{});
  }
}

TEST_F(OutputDirCli, ARunWhileAnotherWritesTheDirectoryFailsAtOnceAndAKilledOneBreaksNothing) {
  const pid_t first = start(long_run_into("shared"));
  ASSERT_TRUE(wait_for_claim(path("shared"), first));
  expect_early_failure(run({"run", "paper-force", "--set", "duration=2", "--out", "shared"}),
                       {"shared: another quadforce process is writing into it (pid " +
                        std::to_string(first) + " on host "});
  ::kill(first, SIGKILL);
  EXPECT_EQ(end_signal(first), SIGKILL);
  EXPECT_EQ(names_in(path("shared")).size(), 2u);  // its lock file and staging directory

  const Result next = run({"run", "paper-force", "--set", "duration=2", "--out", "shared"});
  ASSERT_EQ(next.exit_code, 0) << next.err;
  EXPECT_EQ(names_in(path("shared")), kRunFiles);
}

}  // namespace
