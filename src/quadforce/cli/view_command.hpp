// `quadforce view RUN_DIR [--out FILE.html] [--replay-rate-hz HZ]`: a finished run as one
// self-contained HTML page, a 3D replay beside its force and altitude plots (view/run_view.hpp,
// docs/viewer.md).
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace quadforce::cli {

struct ViewOptions {
  std::string run_dir;
  std::string out;  ///< empty: RUN_DIR/view.html
  double replay_rate_hz = 250.0;
};

/// Adds the `view` subcommand to `app`; its arguments land in `options`.
CLI::App* add_view_command(CLI::App& app, ViewOptions& options);

/// Reads the run, writes the page (all or nothing) and prints what it wrote; returns 0. Throws
/// on errors (a run directory without scenario.yaml or a trajectory, an unwritable FILE).
int run_view_command(const ViewOptions& options);

}  // namespace quadforce::cli
