// Running programs as a user would, each test in a fresh temporary directory: exit code,
// stdout and stderr. Shared by the CLI suites.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace quadforce::testing_support {

namespace fs = std::filesystem;

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

/// The names of the entries of a directory, sorted; without the manifest that every output
/// directory holds (.quadforce-manifest.json, checked by tests/io/files_test.cpp), so that a
/// test lists the outputs themselves. Any other file, hidden or not, is listed.
inline std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name != ".quadforce-manifest.json") names.insert(name);
  }
  return names;
}

/// Single-quotes a word for /bin/sh.
inline std::string shell_quoted(const std::string& word) {
  std::string q = "'";
  for (char ch : word) {
    if (ch == '\'') {
      q += "'\\''";
    } else {
      q += ch;
    }
  }
  return q + "'";
}

/// A test with its own temporary working directory, removed afterwards.
class TempDirTest : public testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "quadforce-test-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  /// Runs `program args...` in the test's directory, with `env` ("NAME=value") added.
  CommandResult command(const std::string& program, const std::vector<std::string>& args,
                        const std::vector<std::string>& env = {}) const {
    std::string line = "cd " + shell_quoted(dir_.string()) + " && env";
    for (const std::string& e : env) line += ' ' + shell_quoted(e);
    line += ' ' + shell_quoted(program);
    for (const std::string& a : args) line += ' ' + shell_quoted(a);
    line += " >" + shell_quoted((dir_ / "stdout.txt").string());
    line += " 2>" + shell_quoted((dir_ / "stderr.txt").string());
    return collect(std::system(line.c_str()));
  }

  /// The result of a finished command whose output went to stdout.txt and stderr.txt in the
  /// test's directory (both removed here), from its wait status.
  CommandResult collect(int wait_status) const {
    CommandResult r;
    r.exit_code = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : -1;
    r.out = read_file(dir_ / "stdout.txt");
    r.err = read_file(dir_ / "stderr.txt");
    fs::remove(dir_ / "stdout.txt");
    fs::remove(dir_ / "stderr.txt");
    return r;
  }

  fs::path path(const std::string& name) const { return dir_ / name; }

  fs::path dir_;
};

}  // namespace quadforce::testing_support
