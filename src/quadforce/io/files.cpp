#include "quadforce/io/files.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>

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

std::optional<std::string> read_text_file(const std::string& path) {
  try {
    return read_text_file(path, std::numeric_limits<std::uint64_t>::max(), "file");
  } catch (const FileReadError&) {
    return std::nullopt;
  }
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
  std::error_code ec;
  const fs::path target(dir);
  const bool existed = fs::exists(target, ec);
  if (existed && !fs::is_directory(target, ec)) {
    throw OutputError(fmt::format("{}: exists and is not a directory", dir));
  }
  // Everything is written into a staging directory beside the target first.
  const fs::path staging = target.string() + ".partial";
  fs::remove_all(staging, ec);
  if (!fs::create_directories(staging, ec)) {
    throw OutputError(fmt::format("{}: cannot create the output directory: {}", dir,
                                  ec ? ec.message() : std::string("it already exists")));
  }
  const auto fail = [&](const std::string& why) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    throw OutputError(fmt::format("{}: {}", dir, why));
  };
  for (const auto& [name, content] : files) {
    std::ofstream out(staging / name, std::ios::binary | std::ios::trunc);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.close();
    if (!out) fail("cannot write " + name);
  }
  if (!existed) {
    // One rename: the directory appears complete or not at all.
    fs::rename(staging, target, ec);
    if (ec) fail("cannot move the output into place: " + ec.message());
    return;
  }
  // Into an existing directory: one rename per file, all within one file system.
  for (const auto& entry : files) {
    fs::rename(staging / entry.name, target / entry.name, ec);
    if (ec) fail("cannot move " + entry.name + " into place: " + ec.message());
  }
  fs::remove(staging, ec);
  for (const std::string& name : stale) {
    fs::remove(target / name, ec);  // false without error if it does not exist
    if (ec) throw OutputError(fmt::format("{}: cannot remove {} of an earlier run: {}", dir, name,
                                          ec.message()));
  }
}

}  // namespace quadforce::io
