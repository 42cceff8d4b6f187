// Output directories (io::OutputDir and write_output_files): checked before any work, staged
// inside the destination, locked against a second writer, published by renames under a
// manifest, and cleaned up without touching what the program did not create. Concurrency is
// tested with real processes (fork); other file systems with a tmpfs mount or /dev/shm.
#include <gtest/gtest.h>

#include "quadforce/io/files.hpp"
#include "support/child_process.hpp"
#include "support/command_fixture.hpp"
#include "support/filesystems.hpp"
#include "support/text_assertions.hpp"

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using quadforce::io::OutputDir;
using quadforce::io::OutputError;
using quadforce::io::read_output_manifest;
using quadforce::io::write_output_files;
using quadforce::testing_support::as_unprivileged_child;
using quadforce::testing_support::in_child;
using quadforce::testing_support::kCannotDropRoot;
using quadforce::testing_support::contains;
using quadforce::testing_support::error_message;
using quadforce::testing_support::names_in;
using quadforce::testing_support::read_file;
using quadforce::testing_support::TmpfsMount;
using quadforce::testing_support::write_file;

using Files = std::vector<std::pair<std::string, std::string>>;

const Files kFiles{{"a.txt", "alpha\n"}, {"b.txt", "beta\n"}};

class OutputFiles : public quadforce::testing_support::TempDirTest {};

TEST_F(OutputFiles, TrailingSlashOnANewDirectory) {
  write_output_files(path("new").string() + "/", kFiles);
  EXPECT_EQ(read_file(path("new/a.txt")), "alpha\n");
  EXPECT_EQ(read_file(path("new/b.txt")), "beta\n");
}

TEST_F(OutputFiles, UsersOwnPartialDirectoryIsKept) {
  fs::create_directories(path("out.partial"));
  write_file(path("out.partial/mine.txt"), "mine");
  write_output_files(path("out").string(), kFiles);
  EXPECT_EQ(read_file(path("out/a.txt")), "alpha\n");
  EXPECT_EQ(read_file(path("out.partial/mine.txt")), "mine");
}

TEST_F(OutputFiles, IntoAMountPoint) {
  const TmpfsMount mount(path("mnt"));
  if (!mount.mounted()) GTEST_SKIP() << mount.error();
  ASSERT_TRUE(quadforce::testing_support::on_different_file_systems(dir_, path("mnt")));
  write_output_files(path("mnt").string(), kFiles);
  EXPECT_EQ(read_file(path("mnt/a.txt")), "alpha\n");
  write_output_files(path("mnt/sub").string(), kFiles);  // a new directory on the mount
  EXPECT_EQ(read_file(path("mnt/sub/b.txt")), "beta\n");
}

TEST_F(OutputFiles, ThroughASymlinkOntoAnotherFileSystem) {
  if (!quadforce::testing_support::on_different_file_systems(dir_, "/dev/shm")) {
    GTEST_SKIP() << "/dev/shm is missing or on the same file system as " << dir_;
  }
  std::string pattern = "/dev/shm/quadforce-test-XXXXXX";
  ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
  const fs::path elsewhere = pattern;
  fs::create_directory_symlink(elsewhere, path("link"));
  std::optional<std::string> failure;
  try {
    write_output_files(path("link").string(), kFiles);
  } catch (const OutputError& e) {
    failure = e.what();
  }
  const std::string a = read_file(elsewhere / "a.txt");
  fs::remove_all(elsewhere);
  EXPECT_FALSE(failure) << *failure;
  EXPECT_EQ(a, "alpha\n");
}

TEST_F(OutputFiles, NameComponentOverTheLimit) {
  const std::string name(300, 'n');
  const std::optional<std::string> e =
      error_message<OutputError>([&] { write_output_files(path(name).string(), kFiles); });
  ASSERT_TRUE(e);
  EXPECT_TRUE(contains(*e, "300 bytes, over the limit of 255"));
  EXPECT_LT(e->size(), 400u);  // the name is shortened in the message
  EXPECT_EQ(names_in(dir_), std::set<std::string>{});
}

TEST_F(OutputFiles, PathOverPathMax) {
  // The limit leaves PATH_MAX room for the names below DIR: 4096 - 1 - 128 bytes.
  const auto path_of_length = [&](std::size_t length) {
    std::string deep = dir_.string();
    while (deep.size() + 201 < length) deep += "/" + std::string(200, 'd');
    deep += "/";
    deep += std::string(length - deep.size(), 'e');
    return deep;
  };
  const std::string longest = path_of_length(3967);
  ASSERT_EQ(longest.size(), 3967u);
  write_output_files(longest, kFiles);
  EXPECT_EQ(read_file(longest + "/a.txt"), "alpha\n");
  fs::remove_all(path(std::string(200, 'd')));

  const std::optional<std::string> e =
      error_message<OutputError>([&] { write_output_files(path_of_length(3968), kFiles); });
  ASSERT_TRUE(e);
  EXPECT_TRUE(
      contains(*e, "the path is 3968 bytes, over the limit of 3967 bytes (PATH_MAX = 4096"));
  EXPECT_LT(e->size(), 400u);
  EXPECT_EQ(names_in(dir_), std::set<std::string>{});
}

/// Forks `writers` processes that each write a.txt and b.txt (1 MB, tagged with the
/// writer's number) into `dir` at once; returns each one's exit status (0: it said it wrote).
std::vector<int> concurrent_writers(const fs::path& dir, int writers) {
  int go[2];
  if (::pipe(go) != 0) return {};
  std::vector<pid_t> pids;
  for (int w = 0; w < writers; ++w) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(go[1]);
      char byte = 0;
      if (::read(go[0], &byte, 1) < 0) ::_exit(3);  // all start together when the pipe closes
      const std::string tag = "writer " + std::to_string(w) + "\n";
      std::string big;
      while (big.size() < 1'000'000) big += tag;
      try {
        write_output_files(dir.string(), {{"a.txt", big}, {"b.txt", tag}});
      } catch (const OutputError&) {
        ::_exit(1);
      }
      ::_exit(0);
    }
    pids.push_back(pid);
  }
  ::close(go[0]);
  ::close(go[1]);
  std::vector<int> status;
  for (pid_t pid : pids) {
    int s = 0;
    ::waitpid(pid, &s, 0);
    status.push_back(WIFEXITED(s) ? WEXITSTATUS(s) : -1);
  }
  return status;
}

TEST_F(OutputFiles, ConcurrentWritersNeverClaimSuccessOverMissingFiles) {
  for (int round = 0; round < 20; ++round) {
    const fs::path out = path("shared-" + std::to_string(round));
    const std::vector<int> status = concurrent_writers(out, 3);
    ASSERT_EQ(status.size(), 3u);
    const bool any_success = std::count(status.begin(), status.end(), 0) > 0;
    for (int s : status) EXPECT_TRUE(s == 0 || s == 1) << "round " << round << ": status " << s;
    if (!any_success) continue;
    // One writer's complete set: b.txt names it, a.txt is that writer's big file.
    const std::string b = read_file(out / "b.txt");
    ASSERT_EQ(b.rfind("writer ", 0), 0u) << "round " << round << ": b.txt missing or empty";
    const int w = b[7] - '0';
    EXPECT_EQ(status[static_cast<std::size_t>(w)], 0) << "round " << round;
    const std::string a = read_file(out / "a.txt");
    EXPECT_GE(a.size(), 1'000'000u) << "round " << round;
    EXPECT_EQ(a.substr(0, b.size()), b) << "round " << round << ": a mix of two writers";
  }
}

/// The names in `dir` that the program keeps for itself besides the manifest: the lock file
/// and staging directories. None may be left once an OutputDir is gone.
std::set<std::string> leftovers_in(const fs::path& dir) {
  std::set<std::string> found;
  for (const std::string& n : names_in(dir)) {
    if (n.rfind(".quadforce", 0) == 0) found.insert(n);
  }
  return found;
}

TEST_F(OutputFiles, ASecondWriterFailsAtOnceNamingTheFirst) {
  std::optional<OutputDir> first;
  first.emplace(path("out").string());
  const std::string expected = "out: another quadforce process is writing into it (pid " +
                               std::to_string(::getpid()) + " on host ";
  // Another process, and another object of this process, are refused while `first` holds it.
  EXPECT_EQ(in_child([&] {
              try {
                OutputDir second(path("out").string());
              } catch (const OutputError& e) {
                return std::string(e.what()).find(expected) != std::string::npos ? 0 : 2;
              }
              return 1;
            }),
            0);
  const std::optional<std::string> e =
      error_message<OutputError>([&] { OutputDir again(path("out").string()); });
  ASSERT_TRUE(e);
  EXPECT_TRUE(contains(*e, expected));
  first->commit({{"a.txt", "first\n"}});
  first.reset();
  // Released by the commit: the next writer is welcome.
  EXPECT_EQ(in_child([&] {
              OutputDir next(path("out").string());
              next.commit({{"a.txt", "next\n"}});
              return 0;
            }),
            0);
  EXPECT_EQ(read_file(path("out/a.txt")), "next\n");
  EXPECT_EQ(leftovers_in(path("out")), std::set<std::string>{});
}

TEST_F(OutputFiles, StagingIsInsideTheDestination) {
  OutputDir out(path("out").string() + "/");
  const fs::path staging = out.staging_path();
  EXPECT_EQ(staging.parent_path(), path("out"));
  const std::string prefix = ".quadforce-staging-" + std::to_string(::getpid()) + "-";
  EXPECT_EQ(staging.filename().string().rfind(prefix, 0), 0u);
  EXPECT_TRUE(fs::is_directory(staging));
  EXPECT_EQ(out.path("a.txt"), path("out/a.txt").string());  // one slash
  EXPECT_FALSE(fs::exists(path("out/a.txt")));  // nothing is published before the commit
}

TEST_F(OutputFiles, AbandonedOutputRemovesOnlyWhatItCreated) {
  fs::create_directories(path("mine"));
  write_file(path("mine/notes.txt"), "mine");
  fs::create_directories(path("empty"));
  {
    OutputDir nested(path("mine/new/deeper").string());
    nested.stage("a.txt", "alpha\n");
    OutputDir existing(path("empty").string());
    existing.stage("a.txt", "alpha\n");
  }  // neither committed
  EXPECT_EQ(names_in(path("mine")), std::set<std::string>{"notes.txt"});
  EXPECT_EQ(read_file(path("mine/notes.txt")), "mine");
  EXPECT_TRUE(fs::is_directory(path("empty")));  // existed before: kept, though empty
  EXPECT_EQ(names_in(path("empty")), std::set<std::string>{});
}

TEST_F(OutputFiles, AFileInTheWayIsFoundAndNothingIsLeft) {
  write_file(path("taken"), "x");
  for (const std::string dir : {"taken", "taken/sub", "new/../taken/sub"}) {
    const std::optional<std::string> e =
        error_message<OutputError>([&] { OutputDir out(path(dir).string()); });
    ASSERT_TRUE(e) << dir;
    EXPECT_TRUE(contains(*e, "taken: exists and is not a directory")) << *e;
  }
  EXPECT_EQ(names_in(dir_), std::set<std::string>{"taken"});
  EXPECT_EQ(read_file(path("taken")), "x");
}

TEST_F(OutputFiles, AnUnwritableDirectoryIsFoundAtOnce) {
  // As root, permissions do not apply: the check runs in a child that drops to nobody.
  ASSERT_EQ(::chmod(dir_.c_str(), 0755), 0);
  fs::create_directories(path("locked"));
  ASSERT_EQ(::chmod(path("locked").c_str(), 0555), 0);
  const int status = as_unprivileged_child([&] {
    const auto refused = [&](const std::string& dir, const std::string& why) {
      try {
        OutputDir out(path(dir).string());
      } catch (const OutputError& e) {
        return std::string(e.what()).find(why) != std::string::npos;
      }
      return false;
    };
    const bool existing =
        refused("locked", "locked: cannot write into this directory: Permission denied");
    const bool created = refused("locked/new", "locked/new: cannot create: Permission denied");
    return existing && created ? 0 : 1;
  });
  if (status == kCannotDropRoot) GTEST_SKIP() << "cannot drop root privileges to test permissions";
  EXPECT_EQ(status, 0);
  EXPECT_EQ(names_in(path("locked")), std::set<std::string>{});
}

TEST_F(OutputFiles, AKilledWriterDoesNotBreakTheNext) {
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    OutputDir out(path("out").string());
    out.stage("a.txt", "half of a run\n");
    if (::write(ready[1], "r", 1) != 1) ::_exit(1);
    ::pause();  // killed here, with the lock held and a file staged
    ::_exit(2);
  }
  char byte = 0;
  ASSERT_EQ(::read(ready[0], &byte, 1), 1);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(ready[0]);
  ::close(ready[1]);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_EQ(leftovers_in(path("out")).size(), 2u);  // its lock file and staging directory

  OutputDir next(path("out").string());
  EXPECT_EQ(leftovers_in(path("out")).size(), 2u);  // the dead one's staging is gone: ours
  next.commit({{"b.txt", "beta\n"}});
  EXPECT_EQ(names_in(path("out")), std::set<std::string>{"b.txt"});
  EXPECT_EQ(leftovers_in(path("out")), std::set<std::string>{});
}

TEST_F(OutputFiles, TheManifestListsTheFilesOfTheCommit) {
  EXPECT_FALSE(read_output_manifest(path("out").string()));
  write_output_files(path("out").string(), kFiles);
  const auto first = read_output_manifest(path("out").string());
  ASSERT_TRUE(first);
  ASSERT_EQ(first->files.size(), 2u);
  EXPECT_EQ(first->files[0].name, "a.txt");
  EXPECT_EQ(first->files[0].bytes, 6u);
  EXPECT_EQ(first->files[1].name, "b.txt");

  // A run replaces the list (a.txt is no longer the run's, c.txt superseded b.txt) ...
  write_file(path("out/notes.txt"), "the user's");
  {
    OutputDir out(path("out").string());
    out.commit({{"c.txt", "gamma!\n"}}, /*stale=*/{"b.txt", "never-there.txt"});
  }
  const auto second = read_output_manifest(path("out").string());
  ASSERT_TRUE(second);
  EXPECT_NE(second->commit, first->commit);
  ASSERT_EQ(second->files.size(), 1u);
  EXPECT_EQ(second->files[0].name, "c.txt");
  EXPECT_EQ(second->files[0].bytes, 7u);
  EXPECT_EQ(names_in(path("out")), (std::set<std::string>{"a.txt", "c.txt", "notes.txt"}));

  // ... figures add to it, and files written by another process in the staging directory
  // (as the plot script does) are published too.
  {
    OutputDir out(path("out").string());
    write_file(fs::path(out.staging_path()) / "fig.svg", "<svg/>");
    EXPECT_EQ(out.commit_staged({}, OutputDir::Manifest::kAdd),
              std::vector<std::string>{"fig.svg"});
  }
  const auto third = read_output_manifest(path("out").string());
  ASSERT_TRUE(third);
  std::set<std::string> listed;
  for (const auto& f : third->files) listed.insert(f.name);
  EXPECT_EQ(listed, (std::set<std::string>{"c.txt", "fig.svg"}));
}

TEST_F(OutputFiles, ReservedAndInvalidNamesAreRefused) {
  OutputDir out(path("out").string());
  for (const std::string name : {"", ".", "..", "../escape", "sub/file", ".quadforce.lock",
                                  ".quadforce-manifest.json"}) {
    EXPECT_TRUE(error_message<OutputError>([&] { out.stage(name, "x"); })) << name;
  }
}

TEST_F(OutputFiles, AReaderNeverSeesAMixOfTwoCommits) {
  // A writer commits a.txt and b.txt, both tagged with the commit's number, 60 times; a
  // reader following the documented check (manifest, files, manifest again) must find the
  // same tag in both files whenever the two manifests agree.
  write_output_files(path("out").string(), {{"a.txt", "0"}, {"b.txt", "0"}});
  const pid_t writer = ::fork();
  if (writer == 0) {
    for (int k = 1; k <= 60; ++k) {
      const std::string tag = std::to_string(k);
      write_output_files(path("out").string(), {{"a.txt", tag}, {"b.txt", tag}});
    }
    ::_exit(0);
  }
  int consistent_reads = 0;
  int mixes = 0;
  for (int status = 0; ::waitpid(writer, &status, WNOHANG) == 0;) {
    try {
      const auto before = read_output_manifest(path("out").string());
      const std::string a = read_file(path("out/a.txt"));
      const std::string b = read_file(path("out/b.txt"));
      const auto after = read_output_manifest(path("out").string());
      if (!before || !after || before->commit != after->commit) continue;
      ++consistent_reads;
      if (a != b) ++mixes;
    } catch (const OutputError&) {
      // the manifest was replaced while being read: not a consistent read
    }
  }
  EXPECT_EQ(mixes, 0) << "of " << consistent_reads << " reads judged consistent";
  EXPECT_GT(consistent_reads, 0);
  EXPECT_EQ(read_file(path("out/a.txt")), "60");
}

}  // namespace
