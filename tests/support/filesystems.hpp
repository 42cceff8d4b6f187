// Odd places to write into, for the output tests: another file system (a tmpfs mounted in the
// test's directory, or a symlink into /dev/shm), a read-only file system, and a directory that
// an unprivileged user may not write. Shared by the io and CLI suites.
#pragma once

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>

#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

namespace quadforce::testing_support {

namespace fs = std::filesystem;

/// A tmpfs mounted at a directory (created here) for the life of this object. Mounting needs
/// root (CAP_SYS_ADMIN); `error()` says why it did not happen.
class TmpfsMount {
 public:
  explicit TmpfsMount(const fs::path& at, bool read_only = false) : at_(at) {
    fs::create_directories(at);
    const unsigned long flags = read_only ? static_cast<unsigned long>(MS_RDONLY) : 0UL;
    if (::mount("tmpfs", at.c_str(), "tmpfs", flags, "size=64m") == 0) {
      mounted_ = true;
    } else {
      error_ = "cannot mount a tmpfs at " + at.string() + ": " + std::strerror(errno);
    }
  }
  TmpfsMount(const TmpfsMount&) = delete;
  TmpfsMount& operator=(const TmpfsMount&) = delete;
  ~TmpfsMount() {
    if (mounted_) ::umount2(at_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }

 private:
  fs::path at_;
  bool mounted_ = false;
  std::string error_;
};

/// The device of a path (st_dev), or nullopt if it cannot be stat'ed.
inline std::optional<dev_t> device_of(const fs::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return st.st_dev;
}

/// True when `a` and `b` exist on different file systems: a rename between them fails with
/// EXDEV.
inline bool on_different_file_systems(const fs::path& a, const fs::path& b) {
  const std::optional<dev_t> da = device_of(a);
  const std::optional<dev_t> db = device_of(b);
  return da && db && *da != *db;
}

}  // namespace quadforce::testing_support
