// `quadforce export RUN_DIR --format mcap [--out FILE]`: a finished run as a log file that
// existing tools open (an MCAP file for Foxglove: io/run_mcap.hpp, docs/outputs.md).
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace quadforce::cli {

struct ExportOptions {
  std::string run_dir;
  std::string format;
  std::string out;  ///< empty: RUN_DIR/run.mcap
};

/// Adds the `export` subcommand to `app`; its arguments land in `options`.
CLI::App* add_export_command(CLI::App& app, ExportOptions& options);

/// Reads the run, writes the file (all or nothing) and prints what it wrote; returns 0. Throws
/// on errors (a run directory without scenario.yaml or a trajectory, an unwritable FILE).
int run_export_command(const ExportOptions& options);

}  // namespace quadforce::cli
