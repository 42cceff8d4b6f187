// The `quadforce sweep` binary run as a user would, by fork/exec so that a test can signal it
// mid-run. Shared by the CLI suites of tests/sweep/.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "support/command_fixture.hpp"
#include "support/text_assertions.hpp"

namespace quadforce::sweep_test {

namespace fs = std::filesystem;
using Result = quadforce::testing_support::CommandResult;

/// Runs the binary with fork/exec (not a shell) so that a test can signal it by its pid.
class SweepCli : public quadforce::testing_support::TempDirTest {
 protected:
  /// Starts quadforce with these arguments in the test's directory, stdout and stderr to files.
  pid_t start(const std::vector<std::string>& args) const {
    std::vector<std::string> argv{QUADFORCE_CLI};
    argv.insert(argv.end(), args.begin(), args.end());
    const std::string out = (dir_ / "stdout.txt").string();
    const std::string err = (dir_ / "stderr.txt").string();
    const pid_t pid = ::fork();
    if (pid == 0) {
      if (::chdir(dir_.c_str()) != 0) ::_exit(127);
      const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (o < 0 || e < 0 || ::dup2(o, 1) < 0 || ::dup2(e, 2) < 0) ::_exit(127);
      std::vector<char*> c;
      for (std::string& a : argv) c.push_back(a.data());
      c.push_back(nullptr);
      ::execv(c[0], c.data());
      ::_exit(127);
    }
    return pid;
  }

  Result wait(pid_t pid) const {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return collect(status);
  }

  Result run(const std::vector<std::string>& args) const { return wait(start(args)); }

  /// A failed command: non-zero exit, the causes on stderr, nothing written.
  void expect_failure(const std::vector<std::string>& args,
                      const std::vector<std::string>& causes) {
    SCOPED_TRACE(testing::PrintToString(args));
    const Result r = run(args);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_TRUE(testing_support::starts_with(r.err, "quadforce: error: "));
    for (const std::string& c : causes) EXPECT_TRUE(testing_support::contains(r.err, c)) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    for (const char* dir : {"out", "out.partial", "runs"}) {
      EXPECT_FALSE(fs::exists(path(dir))) << dir << " exists after a failed command";
    }
  }
};

inline std::vector<std::string> with(std::vector<std::string> args,
                                     const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

}  // namespace quadforce::sweep_test
