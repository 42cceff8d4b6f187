// A check run in a forked child, for what the test process itself cannot see: permissions, as
// root (the child drops to nobody), or state a test must not leave in its own process.
#pragma once

#include <functional>

#include <sys/wait.h>
#include <unistd.h>

namespace quadforce::testing_support {

/// The exit status when a child could not drop root privileges (the test then skips).
inline constexpr int kCannotDropRoot = 10;

/// Runs `child` in a forked process; its return value is the exit status seen here (-1 if it
/// died by a signal, 99 if it threw). The child must not use gtest's assertions.
inline int in_child(const std::function<int()>& child) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    int code = 99;
    try {
      code = child();
    } catch (...) {
    }
    ::_exit(code);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// in_child, as user nobody (65534) when run as root, so that file permissions apply;
/// kCannotDropRoot if that fails.
inline int as_unprivileged_child(const std::function<int()>& child) {
  return in_child([&] {
    if (::getuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) return kCannotDropRoot;
    return child();
  });
}

}  // namespace quadforce::testing_support
