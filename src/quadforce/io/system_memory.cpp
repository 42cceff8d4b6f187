#include "quadforce/io/system_memory.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <charconv>
#include <sstream>

#include "quadforce/io/files.hpp"

namespace quadforce::io {
namespace {

/// The number a cgroup limit file holds; 0 for "max" (no limit) or an unreadable file.
std::uint64_t cgroup_limit(const std::string& path) {
  std::string text;
  try {
    text = read_text_file(path, 64, "cgroup limit");
  } catch (const FileReadError&) {
    return 0;
  }
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr == text.data()) return 0;
  return value;
}

/// The lowest limit of the cgroups listed in /proc/self/cgroup; 0 if none.
std::uint64_t cgroup_memory_limit() {
  std::string groups;
  try {
    groups = read_text_file("/proc/self/cgroup", 1 << 16, "cgroup list");
  } catch (const FileReadError&) {
    return 0;
  }
  std::uint64_t lowest = 0;
  std::istringstream lines(groups);
  for (std::string line; std::getline(lines, line);) {
    // "0::/path" (v2) or "N:memory:/path" (v1, the memory controller among others).
    const auto first = line.find(':');
    const auto second = first == std::string::npos ? first : line.find(':', first + 1);
    if (second == std::string::npos) continue;
    const std::string controllers = line.substr(first + 1, second - first - 1);
    const std::string path = line.substr(second + 1);
    std::uint64_t limit = 0;
    if (controllers.empty()) {
      limit = cgroup_limit("/sys/fs/cgroup" + path + "/memory.max");
    } else if (("," + controllers + ",").find(",memory,") != std::string::npos) {
      limit = cgroup_limit("/sys/fs/cgroup/memory" + path + "/memory.limit_in_bytes");
    }
    if (limit != 0 && (lowest == 0 || limit < lowest)) lowest = limit;
  }
  return lowest;
}

}  // namespace

std::uint64_t usable_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGESIZE);
  std::uint64_t usable = 0;
  if (pages > 0 && page_size > 0) {
    usable = static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page_size);
  }
  const std::uint64_t cgroup = cgroup_memory_limit();
  if (cgroup != 0 && (usable == 0 || cgroup < usable)) usable = cgroup;
  return usable;
}

std::string describe_bytes(std::uint64_t bytes) {
  const double b = static_cast<double>(bytes);
  if (b < 1e6) return fmt::format("{:.3g} kB", b / 1e3);
  if (b < 1e9) return fmt::format("{:.3g} MB", b / 1e6);
  if (b < 1e12) return fmt::format("{:.3g} GB", b / 1e9);
  return fmt::format("{:.3g} TB", b / 1e12);
}

}  // namespace quadforce::io
