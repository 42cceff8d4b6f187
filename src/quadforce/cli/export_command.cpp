// `quadforce export` (export_command.hpp).
#include "quadforce/cli/export_command.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>

#include "quadforce/io/files.hpp"
#include "quadforce/io/run_mcap.hpp"

namespace quadforce::cli {

namespace {

/// Writes `bytes` to `path` through a temporary file beside it and a rename: a reader sees the
/// old file or the whole new one, never a part.
void write_file_atomically(const std::string& path, std::string_view bytes) {
  const std::string tmp = fmt::format("{}.tmp-{}", path, ::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw io::OutputError(fmt::format("{}: cannot create the file: {}", tmp, std::strerror(errno)));
  }
  int err = io::write_all(fd, bytes);
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err == 0 && std::rename(tmp.c_str(), path.c_str()) != 0) err = errno;
  if (err != 0) {
    ::unlink(tmp.c_str());
    throw io::OutputError(fmt::format("{}: cannot write the file: {}", path, std::strerror(err)));
  }
}

}  // namespace

CLI::App* add_export_command(CLI::App& app, ExportOptions& o) {
  CLI::App* sub = app.add_subcommand(
      "export", "Write a finished run as a log that other tools open: --format mcap, an MCAP "
                "file for Foxglove (3D scene, pose, signals)");
  sub->add_option("run_dir", o.run_dir, "Run directory (scenario.yaml and trajectory.npy or .csv)")
      ->required();
  sub->add_option("--format", o.format, "Log format: mcap")
      ->required()
      ->check(CLI::IsMember({"mcap"}));
  sub->add_option("--out", o.out, "Output file (default RUN_DIR/run.mcap)");
  return sub;
}

int run_export_command(const ExportOptions& o) {
  // Claimed before the work, as the other commands do: a busy run directory fails at once.
  std::optional<io::OutputDir> run_out;
  if (o.out.empty()) run_out.emplace(o.run_dir);
  const io::RunMcap mcap =
      io::run_dir_to_mcap(o.run_dir, std::string("quadforce ") + QUADFORCE_VERSION);
  std::string written;
  if (run_out) {
    run_out->commit({{"run.mcap", mcap.bytes}}, {}, io::OutputDir::Manifest::kAdd);
    written = run_out->path("run.mcap");
  } else {
    write_file_atomically(o.out, mcap.bytes);
    written = o.out;
  }
  fmt::print("wrote {} ({} bytes): /tf {}, /signals {}, /vehicle {}, /scene {} messages\n",
             written, mcap.bytes.size(), mcap.tf_messages, mcap.signal_messages,
             mcap.vehicle_messages, mcap.scene_messages);
  return 0;
}

}  // namespace quadforce::cli
