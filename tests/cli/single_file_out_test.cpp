// The single-file outputs (`export` and `view`, with and without --out) against what may stand
// where they write, and the readers against what may stand where they read: every refused
// write leaves the target and the run directory byte for byte as they were. Written from the
// classes of issue 25 (docs/outputs.md, "One file made from a run").
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/command_fixture.hpp"
#include "support/manifest_names.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "quadforce/io/files.hpp"

namespace {

using quadforce::testing_support::CommandResult;
using quadforce::testing_support::manifest_names;
using quadforce::testing_support::read_file;
using quadforce::testing_support::shell_quoted;
using quadforce::testing_support::TempDirTest;
using quadforce::testing_support::write_file;
namespace fs = std::filesystem;

/// Every entry below `dir` (hidden ones included) with its kind and bytes: two equal snapshots
/// mean that nothing was created, removed or changed.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> s;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = fs::relative(e.path(), dir).string();
    if (e.is_symlink()) {
      s[name] = "symlink -> " + fs::read_symlink(e.path()).string();
    } else if (e.is_regular_file()) {
      s[name] = "file " + read_file(e.path());
    } else {
      s[name] = e.is_directory() ? "directory" : "special";
    }
  }
  return s;
}

bool listed(const fs::path& dir, const std::string& name) {
  const std::vector<std::string> names = manifest_names(dir);
  return std::find(names.begin(), names.end(), name) != names.end();
}

class SingleFileOut : public TempDirTest {
 protected:
  void make_run(const std::string& dir, const std::vector<std::string>& more = {}) const {
    std::vector<std::string> args{"run", "paper-force", "--set", "duration=0.5", "--out", dir};
    args.insert(args.end(), more.begin(), more.end());
    const CommandResult r = command(QUADFORCE_CLI, args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  /// `args` fails with exit 1 and every one of `causes` in its message, and the test's
  /// directory is byte for byte as before.
  void expect_refused(const std::vector<std::string>& args,
                      const std::vector<std::string>& causes) const {
    const auto before = snapshot(dir_);
    const CommandResult r = command(QUADFORCE_CLI, args);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    for (const std::string& c : causes) EXPECT_NE(r.err.find(c), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_TRUE(snapshot(dir_) == before) << "changed by: " << args.front() << " " << args.back();
  }
};

TEST_F(SingleFileOut, AFileOfTheInputRunOrOfAnotherRunIsNeverReplaced) {
  make_run("run");
  make_run("other");
  for (const char* target : {"run/trajectory.csv", "run/summary.json", "run/scenario.yaml",
                             "other/trajectory.csv", "other/summary.json"}) {
    SCOPED_TRACE(target);
    expect_refused({"view", "run", "--out", target},
                   {std::string(target) + ": is a file of the output in",
                    "(listed in its manifest), not a .html file"});
    expect_refused({"export", "run", "--format", "mcap", "--out", target},
                   {"not a .mcap file"});
  }
  // Their own names are no files to write either, nor is a file in a writer's staging
  // directory (it would be published with that writer's output).
  fs::create_directory(path("run/.quadforce-staging-1-abcdef"));
  for (const char* target : {"run/.quadforce-manifest.json", "other/.quadforce.lock",
                             ".quadforce-manifest.json", "run/.quadforce-staging-1-abcdef/x.html"}) {
    SCOPED_TRACE(target);
    expect_refused({"view", "run", "--out", target}, {"names that start with '.quadforce'"});
  }
}

TEST_F(SingleFileOut, AnOutInARunDirectoryGoesThroughItsLockAndManifest) {
  make_run("run");
  make_run("other");
  // Another name in a run directory of ours: written, and listed with that run's files.
  CommandResult r = command(QUADFORCE_CLI, {"view", "run", "--out", "other/run-page.html"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(listed(path("other"), "run-page.html"));
  EXPECT_TRUE(listed(path("other"), "trajectory.csv"));
  // A file of the same kind that the manifest lists is replaced, and stays listed.
  r = command(QUADFORCE_CLI, {"view", "other", "--out", "other/run-page.html"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(listed(path("other"), "run-page.html"));
  // While another process holds that directory's lock, the write is refused before the work.
  const int lock = ::open(path("other/.quadforce.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(lock, 0);
  ASSERT_EQ(::flock(lock, LOCK_EX), 0);
  expect_refused({"export", "run", "--format", "mcap", "--out", "other/x.mcap"},
                 {"another quadforce process is writing into it"});
  ::close(lock);
}

TEST_F(SingleFileOut, DevicesFifosSocketsDirectoriesAndLinksAreRefused) {
  make_run("run");
  ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0644), 0);
  fs::create_directory(path("dir"));
  write_file(path("victim.txt"), "the user's file\n");
  fs::create_symlink("victim.txt", path("link.html"));
  const int sock = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::string sock_path = path("sock").string();
  ASSERT_LT(sock_path.size(), sizeof addr.sun_path);
  std::copy(sock_path.begin(), sock_path.end(), addr.sun_path);
  ASSERT_EQ(::bind(sock, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const std::vector<std::pair<std::string, std::string>> cases{
      {"fifo", "fifo: is a FIFO (named pipe); expected a regular file to replace, or a new name"},
      {"sock", "sock: is a socket"},
      {"dir", "dir: is a directory"},
      {"dir/", "dir/: is a directory; expected the path of a file"},
      {"link.html", "link.html: is a symbolic link"},
      {"run/", "is a directory"}};
  for (const auto& [target, cause] : cases) {
    SCOPED_TRACE(target);
    expect_refused({"view", "run", "--out", target}, {cause});
    expect_refused({"export", "run", "--format", "mcap", "--out", target}, {cause});
  }
  ::close(sock);
  EXPECT_EQ(read_file(path("victim.txt")), "the user's file\n");
  // A device: refused by its kind (as root, a regular file would otherwise replace it).
  const auto before = snapshot(dir_);
  const CommandResult r = command(QUADFORCE_CLI, {"view", "run", "--out", "/dev/null"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("/dev/null: is a device"), std::string::npos) << r.err;
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  EXPECT_TRUE(snapshot(dir_) == before);
}

TEST_F(SingleFileOut, TheTemporaryIsNewUnpredictableAndNeverLeftBehind) {
  // In process, so that this process's pid is the writer's: the temporary's old name
  // (FILE.tmp-PID) planted as a symlink onto a victim is neither followed nor removed, and
  // every write leaves the directory holding only the file itself.
  fs::create_directory(path("out"));
  write_file(path("victim"), "victim\n");
  const std::string file = path("out/page.html").string();
  fs::create_symlink(path("victim"), file + ".tmp-" + std::to_string(::getpid()));
  for (int i = 0; i < 50; ++i) quadforce::io::replace_file(file, "page " + std::to_string(i));
  EXPECT_EQ(read_file(file), "page 49");
  EXPECT_EQ(read_file(path("victim")), "victim\n");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(path("out"))) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"page.html", "page.html.tmp-" +
                                                              std::to_string(::getpid())}));
  // A failure (the target turned into a directory) removes the temporary too.
  fs::remove(file);
  fs::create_directory(file);
  EXPECT_THROW(quadforce::io::replace_file(file, "x"), quadforce::io::OutputError);
  EXPECT_EQ(std::distance(fs::directory_iterator(path("out")), fs::directory_iterator()), 2);
}

TEST_F(SingleFileOut, AFailedWriteIntoARunDirectoryKeepsItsManifest) {
  // view.html taken by a directory: refused before anything is staged, and the run's manifest
  // (which a commit used to remove before it found the rename impossible) is untouched.
  make_run("run");
  fs::create_directories(path("run/view.html/inside"));
  expect_refused({"view", "run"}, {"run/view.html: is a directory"});
  EXPECT_TRUE(listed(path("run"), "trajectory.csv"));
  // The run still reads as a complete one.
  const CommandResult r = command(QUADFORCE_CLI, {"export", "run", "--format", "mcap"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_F(SingleFileOut, ARunRemovesOnlyTheFilesOfItsOwnEarlierRun) {
  // A user's own view.html and run.mcap in the directory (no manifest of ours lists them)
  // stay; those an earlier `run --log` wrote and listed are removed as stale.
  fs::create_directory(path("run"));
  write_file(path("run/view.html"), "the user's page\n");
  write_file(path("run/run.mcap"), "the user's log\n");
  write_file(path("run/trajectory.npy"), "the user's array\n");
  make_run("run");
  EXPECT_EQ(read_file(path("run/view.html")), "the user's page\n");
  EXPECT_EQ(read_file(path("run/run.mcap")), "the user's log\n");
  EXPECT_EQ(read_file(path("run/trajectory.npy")), "the user's array\n");
  EXPECT_FALSE(listed(path("run"), "view.html"));
  make_run("logged", {"--log", "mcap,view"});
  EXPECT_TRUE(listed(path("logged"), "view.html"));
  make_run("logged");
  EXPECT_FALSE(fs::exists(path("logged/view.html")));
  EXPECT_FALSE(fs::exists(path("logged/run.mcap")));
}

TEST_F(SingleFileOut, ARunDirectoryWithoutAManifestIsNotReadAndGetsNone) {
  make_run("run");
  fs::remove(path("run/.quadforce-manifest.json"));
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"view", "run"}, {"view", "run", "--out", "page.html"},
        {"export", "run", "--format", "mcap"}}) {
    expect_refused(args, {"run: no .quadforce-manifest.json: not a complete output"});
  }
  EXPECT_FALSE(fs::exists(path("run/.quadforce-manifest.json")));
}

TEST_F(SingleFileOut, AViewDuringRewritesIsOneRunsPageOrAClearError) {
  // Two runs of different lengths rewrite `live` in a loop while `view live --out page.html`
  // reads it, 50 times: each page is byte for byte the page of one run (made beforehand from
  // directories nobody writes), or the view fails saying why, and never exits 0 with a mix.
  make_run("a", {"--set", "duration=0.3"});
  make_run("b", {"--set", "duration=0.4", "--set", "references.force=4"});
  ASSERT_EQ(command(QUADFORCE_CLI, {"view", "a", "--out", "a.html"}).exit_code, 0);
  ASSERT_EQ(command(QUADFORCE_CLI, {"view", "b", "--out", "b.html"}).exit_code, 0);
  const std::string page_a = read_file(path("a.html"));
  const std::string page_b = read_file(path("b.html"));
  ASSERT_NE(page_a, page_b);
  make_run("live", {"--set", "duration=0.3"});
  const std::string q = shell_quoted(QUADFORCE_CLI);
  // The loop in the background, in the test's directory, its output nowhere (so that it
  // holds no pipe of the test's); its pid in writer.pid there.
  const std::string writer =
      "cd " + shell_quoted(dir_.string()) + " || exit 1; while [ ! -e stop ]; do " + q +
      " run paper-force --set duration=0.3 --out live; " + q +
      " run paper-force --set duration=0.4 --set references.force=4 --out live; "
      "done >/dev/null 2>&1 </dev/null & echo $! > writer.pid";
  ASSERT_EQ(std::system(writer.c_str()), 0);
  int pages = 0;
  int refused = 0;
  for (int trial = 0; trial < 50; ++trial) {
    SCOPED_TRACE(trial);
    fs::remove(path("page.html"));
    const CommandResult r = command(QUADFORCE_CLI, {"view", "live", "--out", "page.html"});
    if (r.exit_code == 0) {
      const std::string page = read_file(path("page.html"));
      EXPECT_TRUE(page == page_a || page == page_b) << "a page of neither run";
      ++pages;
    } else {
      EXPECT_EQ(r.exit_code, 1);
      const bool said = r.err.find("was rewritten while it was read") != std::string::npos ||
                        r.err.find("no .quadforce-manifest.json") != std::string::npos ||
                        r.err.find("but the manifest lists") != std::string::npos;
      EXPECT_TRUE(said) << r.err;
      EXPECT_FALSE(fs::exists(path("page.html")));
      ++refused;
    }
  }
  write_file(path("stop"), "");
  const std::string wait = "cd " + shell_quoted(dir_.string()) +
                           " || exit 1; pid=$(cat writer.pid) || exit 1; "
                           "while kill -0 \"$pid\" 2>/dev/null; do sleep 0.05; done";
  ASSERT_EQ(std::system(wait.c_str()), 0);
  EXPECT_EQ(pages + refused, 50);
  std::printf("[ trials ] %d pages of one run, %d refused during a rewrite\n", pages, refused);
}

}  // namespace
