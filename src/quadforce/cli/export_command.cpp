// `quadforce export` (export_command.hpp).
#include "quadforce/cli/export_command.hpp"

#include <fmt/format.h>

#include <string>

#include "quadforce/io/files.hpp"
#include "quadforce/io/run_mcap.hpp"

namespace quadforce::cli {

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
  io::RunDirFile file(o.run_dir, "run.mcap", o.out);
  const io::RunMcap mcap =
      io::run_dir_to_mcap(o.run_dir, std::string("quadforce ") + QUADFORCE_VERSION);
  const std::string written = file.write(mcap.bytes);
  fmt::print("wrote {} ({} bytes): /tf {}, /signals {}, /vehicle {}, /scene {} messages\n",
             written, mcap.bytes.size(), mcap.tf_messages, mcap.signal_messages,
             mcap.vehicle_messages, mcap.scene_messages);
  return 0;
}

}  // namespace quadforce::cli
