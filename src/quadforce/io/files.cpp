#include "quadforce/io/files.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <climits>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <system_error>

#include <dirent.h>
#include <fcntl.h>
#include <pthread.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace quadforce::io {

namespace fs = std::filesystem;

std::string read_text_file(const std::string& path, std::uint64_t max_bytes,
                           std::string_view what) {
  const auto failure = [&](int error) {
    return FileReadError(fmt::format("{}: cannot read the {}: {}", path, what,
                                     std::generic_category().message(error)));
  };
  const auto too_large = [&] {
    return FileReadError(fmt::format("{}: the {} is larger than the limit of {} bytes", path,
                                     what, max_bytes));
  };
  // Opened without blocking, so that a FIFO without a writer does not hang the open (it then
  // reads as empty); reads block as usual.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw failure(errno);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } const closer{fd};  // closed on every way out
  struct stat info {};
  if (::fstat(fd, &info) != 0) throw failure(errno);
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) < 0) throw failure(errno);
  if (S_ISDIR(info.st_mode)) throw failure(EISDIR);
  std::string text;
  if (S_ISREG(info.st_mode)) {
    // A regular file states its size: refused before reading, or read with one allocation.
    if (static_cast<std::uint64_t>(info.st_size) > max_bytes) throw too_large();
    text.reserve(static_cast<std::size_t>(info.st_size));
  }
  // Devices, pipes and files that grow while read: a chunk at a time, up to one byte past the
  // limit.
  char chunk[65536];
  for (;;) {
    const ssize_t got = ::read(fd, chunk, sizeof chunk);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw failure(errno);
    if (got == 0) break;
    if (static_cast<std::uint64_t>(got) > max_bytes - text.size()) throw too_large();
    text.append(chunk, static_cast<std::size_t>(got));
  }
  return text;
}


namespace {

// Everything the program keeps in an output directory besides the outputs starts with
// ".quadforce": the names a caller may not use for its files.
constexpr const char* kLockName = ".quadforce.lock";
constexpr const char* kManifestName = ".quadforce-manifest.json";
constexpr std::string_view kStagingPrefix = ".quadforce-staging-";
constexpr std::string_view kReserved = ".quadforce";
// The temporary files of replace_file: in the target's directory, so that the rename is atomic.
constexpr std::string_view kTmpPrefix = ".quadforce-tmp-";
constexpr const char* kManifestFormat = "quadforce output manifest 1";
// Room kept under PATH_MAX for the names below DIR (staging directory and file name), so that
// the path of every file written is a valid path too.
constexpr std::size_t kRoomForNames = 128;
constexpr std::size_t kMaxDirPath = PATH_MAX - 1 - kRoomForNames;

std::string errno_text(int error) { return std::strerror(error); }

/// A name or path shortened for a message: a 10 kB argument is not echoed whole.
std::string shortened(std::string_view text) {
  constexpr std::size_t kKeep = 60;
  if (text.size() <= 2 * kKeep) return std::string(text);
  return fmt::format("{}...{}", text.substr(0, kKeep), text.substr(text.size() - kKeep));
}

void close_fd(int& fd) noexcept {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

/// Removes `name` below `parent_fd` and everything in it; errors are ignored (best effort, for
/// clean-up only).
void remove_tree(int parent_fd, const std::string& name) noexcept {
  const int fd = ::openat(parent_fd, name.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd >= 0) {
    if (DIR* d = ::fdopendir(fd)) {
      std::vector<std::string> entries;
      while (const dirent* e = ::readdir(d)) {
        const std::string_view n(e->d_name);
        if (n != "." && n != "..") entries.emplace_back(n);
      }
      for (const std::string& n : entries) {
        if (::unlinkat(fd, n.c_str(), 0) != 0 && errno == EISDIR) remove_tree(fd, n);
      }
      ::closedir(d);  // closes fd
    } else {
      ::close(fd);
    }
  }
  ::unlinkat(parent_fd, name.c_str(), AT_REMOVEDIR);
}

/// The names in the directory `fd` (without . and ..), in directory order.
std::vector<std::string> entries_of(int fd) {
  std::vector<std::string> names;
  const int own = ::dup(fd);  // fdopendir takes the descriptor; the caller keeps its own
  DIR* d = own >= 0 ? ::fdopendir(own) : nullptr;
  if (d == nullptr) {
    if (own >= 0) ::close(own);
    return names;
  }
  ::rewinddir(d);
  while (const dirent* e = ::readdir(d)) {
    const std::string_view n(e->d_name);
    if (n != "." && n != "..") names.emplace_back(n);
  }
  ::closedir(d);
  return names;
}

std::string random_letters(std::size_t count) {
  static constexpr std::string_view kLetters =
      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  std::random_device device;
  std::string text;
  for (std::size_t i = 0; i < count; ++i) text += kLetters[device() % kLetters.size()];
  return text;
}

std::string host_name() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) return "unknown";
  return host;
}

/// Why `name` in the directory `dir_fd` cannot be replaced by a rename, or "" when it can: it
/// is absent or a regular file. A symbolic link is not followed (the rename would replace the
/// link, not its target: the user named a link, so it is said).
std::string not_replaceable(int dir_fd, const std::string& name) {
  struct stat st {};
  if (::fstatat(dir_fd, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) {
    return errno == ENOENT ? std::string() : "cannot inspect it: " + errno_text(errno);
  }
  if (S_ISREG(st.st_mode)) return {};
  std::string_view kind = "is not a regular file";
  if (S_ISDIR(st.st_mode)) kind = "is a directory";
  if (S_ISLNK(st.st_mode)) kind = "is a symbolic link (name the file it points to instead)";
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) kind = "is a device";
  if (S_ISFIFO(st.st_mode)) kind = "is a FIFO (named pipe)";
  if (S_ISSOCK(st.st_mode)) kind = "is a socket";
  return fmt::format("{}; expected a regular file to replace, or a new name", kind);
}

/// A file path cut into its directory and its last name ("a/b" -> "a", "b"; "b" -> ".", "b").
struct DirAndName {
  std::string dir;
  std::string name;
};
DirAndName split_file_path(const std::string& path) {
  if (path.empty()) throw OutputError("output file: the path is empty");
  const std::size_t slash = path.rfind('/');
  DirAndName d{slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash),
               slash == std::string::npos ? path : path.substr(slash + 1)};
  if (d.name.empty() || d.name == "." || d.name == "..") {
    throw OutputError(fmt::format("{}: is a directory; expected the path of a file",
                                  shortened(path)));
  }
  if (d.name.size() > NAME_MAX) {
    throw OutputError(fmt::format("{}: the name is {} bytes, over the limit of {} (NAME_MAX)",
                                  shortened(path), d.name.size(), NAME_MAX));
  }
  // Every name of the path: a file put into another writer's staging directory would be
  // published with its output.
  for (std::size_t begin = 0; begin < path.size();) {
    const std::size_t end = std::min(path.find('/', begin), path.size());
    if (std::string_view(path).substr(begin, end - begin).starts_with(kReserved)) {
      throw OutputError(fmt::format("{}: names that start with '{}' are quadforce's own (locks, "
                                    "manifests, staging and temporary files); choose another "
                                    "name",
                                    shortened(path), kReserved));
    }
    begin = end + 1;
  }
  return d;
}

/// An open directory, closed on every way out.
class DirFd {
 public:
  /// Throws OutputError "SHOWN: cannot open its directory DIR: CAUSE".
  DirFd(const std::string& dir, const std::string& shown)
      : fd_(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)) {
    if (fd_ < 0) {
      throw OutputError(fmt::format("{}: cannot open its directory {}: {}", shortened(shown),
                                    shortened(dir), errno_text(errno)));
    }
  }
  DirFd(const DirFd&) = delete;
  DirFd& operator=(const DirFd&) = delete;
  ~DirFd() { ::close(fd_); }
  int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

int write_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n >= 0) {
      bytes.remove_prefix(static_cast<std::size_t>(n));
    } else if (errno != EINTR) {
      return errno;
    }
  }
  return 0;
}

namespace {

/// Writes the new file `name` in directory `dir_fd` with `bytes`, flushed to the disk (so that
/// after a crash a file the manifest lists is whole); 0, or the errno of the failure.
int write_synced(int dir_fd, const char* name, std::string_view bytes) {
  const int fd = ::openat(dir_fd, name, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) return errno;
  int error = write_all(fd, bytes);
  if (error == 0 && ::fsync(fd) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  return error;
}

/// The signals that end a command from outside: a commit holds them until it is done, so
/// that none leaves a directory half renamed.
sigset_t ending_signals() {
  sigset_t set;
  sigemptyset(&set);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&set, s);
  return set;
}

/// Holds the ending signals for its lifetime (they are delivered after it).
class HeldSignals {
 public:
  HeldSignals() {
    const sigset_t set = ending_signals();
    ::pthread_sigmask(SIG_BLOCK, &set, &before_);
  }
  HeldSignals(const HeldSignals&) = delete;
  HeldSignals& operator=(const HeldSignals&) = delete;
  ~HeldSignals() { ::pthread_sigmask(SIG_SETMASK, &before_, nullptr); }

 private:
  sigset_t before_{};
};

// The output that OnSignal::kRemove removes; one at a time.
std::atomic<const OutputDir*> g_removed_on_signal{nullptr};
struct sigaction g_previous_actions[3];
constexpr int kEndingSignals[3] = {SIGINT, SIGTERM, SIGHUP};

}  // namespace

void replace_file(const std::string& path, std::string_view bytes) {
  const DirAndName target = split_file_path(path);
  const DirFd dir(target.dir, path);
  const auto fail = [&](const std::string& why) {
    throw OutputError(fmt::format("{}: {}", shortened(path), why));
  };
  if (const std::string why = not_replaceable(dir.get(), target.name); !why.empty()) fail(why);
  const HeldSignals held;  // a Ctrl-C comes after the temporary is renamed or removed
  std::string tmp;
  int fd = -1;
  for (int attempt = 0; fd < 0; ++attempt) {
    tmp = std::string(kTmpPrefix) + random_letters(16);
    fd = ::openat(dir.get(), tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC,
                  0666);
    if (fd < 0 && (errno != EEXIST || attempt == 100)) {
      fail(fmt::format("cannot create a temporary file in {}: {}", shortened(target.dir),
                       errno_text(errno)));
    }
  }
  int error = write_all(fd, bytes);
  if (error == 0 && ::fsync(fd) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  std::string why = error != 0 ? "cannot write the file: " + errno_text(error)
                               : not_replaceable(dir.get(), target.name);
  if (why.empty() && ::renameat(dir.get(), tmp.c_str(), dir.get(), target.name.c_str()) != 0) {
    why = "cannot move the file into place: " + errno_text(errno);
  }
  if (!why.empty()) {
    ::unlinkat(dir.get(), tmp.c_str(), 0);
    fail(why);
  }
  ::fsync(dir.get());  // the rename on disk
}

void OutputDir::on_signal(int signal) noexcept {
  if (const OutputDir* out = g_removed_on_signal.load()) out->remove_in_signal_handler();
  // Then as if it had not been caught: the process ends by the signal (exit status 128 + n).
  ::signal(signal, SIG_DFL);
  ::raise(signal);
}

void OutputDir::remove_in_signal_handler() const noexcept {
  // Only system calls on what is already at hand: nothing here may allocate. The staging
  // directory is empty outside a commit (which holds the signals); the lock itself ends with
  // the process.
  if (done_ || dir_fd_ < 0) return;
  if (!staging_name_.empty()) ::unlinkat(dir_fd_, staging_name_.c_str(), AT_REMOVEDIR);
  if (lock_fd_ >= 0) ::unlinkat(dir_fd_, kLockName, 0);
  for (auto it = created_.rbegin(); it != created_.rend(); ++it) {
    ::unlinkat(it->parent_fd, it->name.c_str(), AT_REMOVEDIR);
  }
}

OutputDir::OutputDir(std::string dir, OnSignal on_signal) : dir_(std::move(dir)) {
  // A signal meanwhile comes after, when what exists is known (and removed, with kRemove).
  const HeldSignals held;
  try {
    open_path();
    lock();
    // Every live writer holds the lock while its staging directory exists: those left now
    // are of writers that were killed.
    for (const std::string& name : entries_of(dir_fd_)) {
      if (name.starts_with(kStagingPrefix)) remove_tree(dir_fd_, name);
      // Temporary files of replace_file, written only under this lock in DIR (the journal's
      // checkpoints): those left are of writers that were killed.
      if (name.starts_with(kTmpPrefix)) ::unlinkat(dir_fd_, name.c_str(), 0);
    }
    if (const std::optional<OutputManifest> m = read_output_manifest(dir_)) listed_ = m->files;
    make_staging();
    if (on_signal == OnSignal::kRemove) {
      const OutputDir* none = nullptr;
      if (!g_removed_on_signal.compare_exchange_strong(none, this)) {
        fail("OnSignal::kRemove: another output is removed on a signal already");
      }
      removed_on_signal_ = true;
      struct sigaction action {};
      action.sa_handler = &OutputDir::on_signal;
      sigemptyset(&action.sa_mask);
      for (std::size_t i = 0; i < 3; ++i) {
        ::sigaction(kEndingSignals[i], &action, &g_previous_actions[i]);
      }
    }
  } catch (...) {
    release();
    throw;
  }
}

OutputDir::~OutputDir() {
  const HeldSignals held;  // the handler must not see the clean-up half done
  if (removed_on_signal_) {
    for (std::size_t i = 0; i < 3; ++i) {
      ::sigaction(kEndingSignals[i], &g_previous_actions[i], nullptr);
    }
    g_removed_on_signal = nullptr;
  }
  release();
}

void OutputDir::fail(const std::string& why) const {
  throw OutputError(fmt::format("{}: {}", shortened(dir_), why));
}

void OutputDir::open_path() {
  if (dir_.empty()) throw OutputError("output directory: the path is empty");
  if (dir_.size() > kMaxDirPath) {
    fail(fmt::format("the path is {} bytes, over the limit of {} bytes (PATH_MAX = {}, less room "
                     "for the names of the files in it)",
                     dir_.size(), kMaxDirPath, PATH_MAX));
  }
  // Every name first, so that nothing is created for a path that cannot be used.
  for (std::size_t begin = 0; begin < dir_.size();) {
    const std::size_t end = std::min(dir_.find('/', begin), dir_.size());
    const std::string_view name(dir_.data() + begin, end - begin);
    if (name.size() > NAME_MAX) {
      fail(fmt::format("the name '{}' is {} bytes, over the limit of {} (NAME_MAX)",
                       shortened(name), name.size(), NAME_MAX));
    }
    begin = end + 1;
  }
  int fd = ::open(dir_[0] == '/' ? "/" : ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) fail("cannot open the " + std::string(dir_[0] == '/' ? "root" : "current") +
                   " directory: " + errno_text(errno));
  for (std::size_t begin = 0; begin < dir_.size();) {
    const std::size_t end = std::min(dir_.find('/', begin), dir_.size());
    const std::string name = dir_.substr(begin, end - begin);
    const std::string so_far = dir_.substr(0, end);  // for messages: the path up to `name`
    begin = end + 1;
    if (name.empty() || name == ".") continue;
    const auto open_next = [&] {
      return ::openat(fd, name.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    };
    int next = open_next();
    if (next < 0 && errno == ENOENT) {
      if (::mkdirat(fd, name.c_str(), 0777) == 0) {
        created_.push_back({::dup(fd), name});
      } else if (errno != EEXIST) {  // EEXIST: another process made it meanwhile
        const int error = errno;
        ::close(fd);
        throw OutputError(fmt::format("{}: cannot create: {}", shortened(so_far),
                                      errno_text(error)));
      }
      next = open_next();
    }
    if (next < 0) {
      const int error = errno;
      ::close(fd);
      if (error == ENOTDIR) {
        throw OutputError(fmt::format("{}: exists and is not a directory", shortened(so_far)));
      }
      throw OutputError(fmt::format("{}: cannot open: {}", shortened(so_far), errno_text(error)));
    }
    ::close(fd);
    fd = next;
  }
  dir_fd_ = fd;
}

void OutputDir::lock() {
  // The lock file is removed by its holder when it is done. A process that opened it just
  // before may then lock the removed file, so a lock counts only if the file it locked is
  // still the one at that name.
  for (int attempt = 0;; ++attempt) {
    int fd = ::openat(dir_fd_, kLockName, O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0) fail("cannot write into this directory: " + errno_text(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      if (error != EWOULDBLOCK) {
        ::close(fd);
        fail(fmt::format("cannot lock {}: {}", kLockName, errno_text(error)));
      }
      char holder[256] = {};
      const ssize_t n = ::pread(fd, holder, sizeof holder - 1, 0);
      ::close(fd);
      std::string who(holder, n > 0 ? static_cast<std::size_t>(n) : 0);
      while (!who.empty() && (who.back() == '\n' || who.back() == ' ')) who.pop_back();
      fail(fmt::format("another quadforce process is writing into it ({}); wait for it to "
                       "finish, or write elsewhere",
                       who.empty() ? "its pid is not known yet" : who));
    }
    struct stat locked {};
    struct stat named {};
    if (::fstat(fd, &locked) == 0 &&
        ::fstatat(dir_fd_, kLockName, &named, AT_SYMLINK_NOFOLLOW) == 0 &&
        locked.st_dev == named.st_dev && locked.st_ino == named.st_ino) {
      lock_fd_ = fd;
      break;
    }
    ::close(fd);
    if (attempt == 100) fail(fmt::format("cannot lock {}: it keeps being replaced", kLockName));
  }
  const std::string holder = fmt::format("pid {} on host {}\n", ::getpid(), host_name());
  if (::ftruncate(lock_fd_, 0) != 0 || ::pwrite(lock_fd_, holder.data(), holder.size(), 0) < 0) {
    fail(fmt::format("cannot write {}: {}", kLockName, errno_text(errno)));
  }
}

void OutputDir::make_staging() {
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string name = fmt::format("{}{}-{}", kStagingPrefix, ::getpid(), random_letters(6));
    if (::mkdirat(dir_fd_, name.c_str(), 0700) != 0) {
      if (errno == EEXIST) continue;
      fail("cannot write into this directory: " + errno_text(errno));
    }
    staging_fd_ = ::openat(dir_fd_, name.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    staging_name_ = std::move(name);
    if (staging_fd_ < 0) fail("cannot open the staging directory: " + errno_text(errno));
    return;
  }
  fail("cannot make a staging directory: every name tried exists");
}

std::string OutputDir::path(std::string_view name) const {
  std::string p = dir_;
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  if (p != "/") p += '/';
  return p.append(name);
}

std::string OutputDir::staging_path() const { return path(staging_name_); }

void OutputDir::stage(std::string_view name, std::string_view content) {
  if (done_) fail("stage() after commit()");
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string_view::npos ||
      name.starts_with(kReserved)) {
    fail(fmt::format("'{}' is not a valid output file name", shortened(name)));
  }
  std::string n(name);
  if (const int error = write_synced(staging_fd_, n.c_str(), content)) {
    fail(fmt::format("cannot write {}: {}", n, errno_text(error)));
  }
  staged_.push_back(std::move(n));
}

std::vector<std::string> OutputDir::commit(const std::vector<OutputFileView>& files,
                                           const std::vector<std::string>& stale,
                                           Manifest manifest) {
  const HeldSignals held;
  for (const OutputFileView& f : files) stage(f.name, f.content);
  return commit_staged(stale, manifest);
}

std::vector<std::string> OutputDir::commit_staged(const std::vector<std::string>& stale,
                                                  Manifest manifest) {
  if (done_) fail("commit() called twice");
  const HeldSignals held;
  // What is in the staging directory: the files staged here, then those another process
  // (the plot script) wrote, sorted.
  std::vector<std::string> names = staged_;
  std::vector<std::string> others;
  for (const std::string& n : entries_of(staging_fd_)) {
    if (std::find(names.begin(), names.end(), n) == names.end()) others.push_back(n);
  }
  std::sort(others.begin(), others.end());
  names.insert(names.end(), others.begin(), others.end());

  nlohmann::ordered_json listed = nlohmann::ordered_json::array();
  for (const std::string& n : names) {
    struct stat st {};
    if (::fstatat(staging_fd_, n.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(st.st_mode) ||
        n.starts_with(kReserved)) {
      fail(fmt::format("the staged '{}' is not a file to publish", shortened(n)));
    }
    listed.push_back({{"name", n}, {"bytes", static_cast<std::uint64_t>(st.st_size)}});
  }
  const auto in = [](const std::vector<std::string>& v, const std::string& name) {
    return std::find(v.begin(), v.end(), name) != v.end();
  };
  if (manifest == Manifest::kAdd) {
    // The files already listed stay listed if they are still there, unchanged in size, and
    // neither rewritten nor superseded now.
    for (const ManifestEntry& e : listed_) {
      struct stat st {};
      if (in(names, e.name) || in(stale, e.name) ||
          ::fstatat(dir_fd_, e.name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0 ||
          !S_ISREG(st.st_mode) || static_cast<std::uint64_t>(st.st_size) != e.bytes) {
        continue;
      }
      listed.push_back({{"name", e.name}, {"bytes", e.bytes}});
    }
  }
  nlohmann::ordered_json m;
  m["format"] = kManifestFormat;
  m["commit"] = fmt::format(
      "{}-{}-{}-{}", host_name(), ::getpid(),
      std::chrono::duration_cast<std::chrono::nanoseconds>(
          std::chrono::system_clock::now().time_since_epoch()).count(),
      random_letters(8));
  m["files"] = std::move(listed);
  const std::string manifest_text = m.dump(2) + "\n";
  if (const int error = write_synced(staging_fd_, kManifestName, manifest_text)) {
    fail(fmt::format("cannot write {}: {}", kManifestName, errno_text(error)));
  }

  // A new set of files (kReplace): the manifest goes first and comes back last, so that while
  // it is missing readers know that the directory is not a complete set. Files added to the
  // run in DIR (kAdd): the old manifest stays until the new one replaces it, so that a commit
  // that fails leaves the run as it was listed.
  if (manifest == Manifest::kReplace && ::unlinkat(dir_fd_, kManifestName, 0) != 0 &&
      errno != ENOENT) {
    fail(fmt::format("cannot remove the old {}: {}", kManifestName, errno_text(errno)));
  }
  for (const std::string& n : names) {
    if (::renameat(staging_fd_, n.c_str(), dir_fd_, n.c_str()) != 0) {
      fail(fmt::format("cannot move {} into place: {}{}", n, errno_text(errno),
                       manifest == Manifest::kReplace
                           ? " (the directory has no manifest now: its files may be a mix of "
                             "two runs)"
                           : ""));
    }
  }
  // Only files our earlier commit listed: a file of the user's is never removed.
  for (const ManifestEntry& e : listed_) {
    if (!in(stale, e.name) || in(names, e.name)) continue;
    if (::unlinkat(dir_fd_, e.name.c_str(), 0) != 0 && errno != ENOENT) {
      fail(fmt::format("cannot remove {} of an earlier run: {}", e.name, errno_text(errno)));
    }
  }
  if (::renameat(staging_fd_, kManifestName, dir_fd_, kManifestName) != 0) {
    fail(fmt::format("cannot move {} into place: {}", kManifestName, errno_text(errno)));
  }
  ::fsync(dir_fd_);  // the renames on disk, before the lock is released
  done_ = true;
  release();
  return names;
}

void OutputDir::release() noexcept {
  if (staging_fd_ >= 0 || !staging_name_.empty()) {
    close_fd(staging_fd_);
    if (dir_fd_ >= 0 && !staging_name_.empty()) remove_tree(dir_fd_, staging_name_);
    staging_name_.clear();
  }
  if (lock_fd_ >= 0) {
    ::unlinkat(dir_fd_, kLockName, 0);  // while still holding it (see lock())
    close_fd(lock_fd_);
  }
  close_fd(dir_fd_);
  // Innermost first; rmdir removes only an empty directory, so what another process put in
  // one meanwhile stays.
  for (auto it = created_.rbegin(); it != created_.rend(); ++it) {
    if (!done_) ::unlinkat(it->parent_fd, it->name.c_str(), AT_REMOVEDIR);
    close_fd(it->parent_fd);
  }
  created_.clear();
}

std::optional<OutputManifest> read_output_manifest(const std::string& dir) {
  const std::string file = (fs::path(dir) / kManifestName).string();
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    if (errno == ENOENT) return std::nullopt;
    throw OutputError(fmt::format("{}: cannot read: {}", file, errno_text(errno)));
  }
  std::ostringstream text;
  text << in.rdbuf();
  const auto bad = [&](const std::string& why) {
    return OutputError(
        fmt::format("{}: {} (expected the manifest that quadforce writes)", file, why));
  };
  const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("format") || j["format"] != kManifestFormat) {
    throw bad(fmt::format("not a '{}'", kManifestFormat));
  }
  OutputManifest m;
  if (!j.contains("commit") || !j["commit"].is_string()) throw bad("no string 'commit'");
  m.commit = j["commit"].get<std::string>();
  if (!j.contains("files") || !j["files"].is_array()) throw bad("no list 'files'");
  for (const nlohmann::json& f : j["files"]) {
    if (!f.is_object() || !f.contains("name") || !f["name"].is_string() || !f.contains("bytes") ||
        !f["bytes"].is_number_unsigned()) {
      throw bad("an entry of 'files' without a string 'name' and an unsigned 'bytes'");
    }
    m.files.push_back({f["name"].get<std::string>(), f["bytes"].get<std::uint64_t>()});
  }
  return m;
}

void write_output_files(const std::string& dir,
                        const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<OutputFileView> views;
  views.reserve(files.size());
  for (const auto& [name, content] : files) views.push_back(OutputFileView{name, content});
  write_output_file_views(dir, views);
}

void write_output_file_views(const std::string& dir, const std::vector<OutputFileView>& files,
                             const std::vector<std::string>& stale) {
  OutputDir out(dir);
  out.commit(files, stale);
}

void OutputDir::check_replaceable(std::string_view name) const {
  if (const std::string why = not_replaceable(dir_fd_, std::string(name)); !why.empty()) {
    throw OutputError(fmt::format("{}: {}", shortened(path(name)), why));
  }
}

namespace {

/// The name's suffix from its last dot ("view.html" -> ".html"), or "".
std::string_view suffix_of(std::string_view name) {
  const std::size_t dot = name.rfind('.');
  return dot == std::string_view::npos ? std::string_view() : name.substr(dot);
}

}  // namespace

RunDirFile::RunDirFile(const std::string& run_dir, std::string name, std::string out)
    : name_(std::move(name)) {
  std::string dir = run_dir;
  std::string shown;  // the target as the user named it
  const std::string default_suffix(suffix_of(name_));
  if (!out.empty()) {
    const DirAndName target = split_file_path(out);
    const DirFd parent(target.dir, out);
    if (const std::string why = not_replaceable(parent.get(), target.name); !why.empty()) {
      throw OutputError(fmt::format("{}: {}", shortened(out), why));
    }
    // A directory of ours (a run's, a sweep's) is written through its lock and manifest, as
    // the default file is: never behind the back of a writer or a reader of it.
    struct stat st {};
    const bool ours = ::fstatat(parent.get(), kManifestName, &st, AT_SYMLINK_NOFOLLOW) == 0 ||
                      ::fstatat(parent.get(), kLockName, &st, AT_SYMLINK_NOFOLLOW) == 0;
    if (!ours) {
      out_ = std::move(out);
      return;
    }
    dir = target.dir;
    name_ = target.name;
    shown = out;
  }
  dir_.emplace(dir);
  if (shown.empty()) shown = dir_->path(name_);
  dir_->check_replaceable(name_);
  for (const ManifestEntry& e : dir_->listed()) {
    if (e.name == name_ && suffix_of(e.name) != default_suffix) {
      throw OutputError(fmt::format(
          "{}: is a file of the output in {} (listed in its manifest), not a {} file: writing "
          "there would replace it; choose another --out",
          shortened(shown), shortened(dir), default_suffix));
    }
  }
}

std::string RunDirFile::write(std::string_view bytes) {
  if (dir_) {
    dir_->check_replaceable(name_);
    dir_->commit({{name_, bytes}}, {}, OutputDir::Manifest::kAdd);
    return dir_->path(name_);
  }
  replace_file(out_, bytes);
  return out_;
}

}  // namespace quadforce::io
