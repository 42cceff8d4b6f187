// `quadforce plot`: the figures of runs (the paper's Fig. 5 and Fig. 6 a-c), drawn by the
// embedded tools/plot_runs.py in a Python 3 with matplotlib.
#pragma once

#include <CLI/CLI.hpp>

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "quadforce/io/files.hpp"

namespace quadforce::cli {

struct PlotOptions {
  std::vector<std::string> run_dirs;
  std::string out;                  ///< empty: the run directory (one run only)
  std::vector<std::string> labels;  ///< legend names of the runs, in order
};

/// Python could not be started.
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Adds the `plot` subcommand to `app`; its arguments land in `options`.
CLI::App* add_plot_command(CLI::App& app, PlotOptions& options);

/// The interpreter to run: $QUADFORCE_PYTHON if set, else /usr/bin/python3 if it exists (where
/// Debian's python3-matplotlib installs), else python3 from PATH.
std::string plot_interpreter();

/// Runs `script` (the text of a Python program) as `PYTHON -c script args...` with SIGINT and
/// SIGQUIT left to it; returns its exit status. With `out`, a successful script's staged files
/// are published into it (added to its manifest) and named on stdout. Throws PlotError if
/// Python cannot be started or is stopped by a signal.
int run_python_script(std::string_view script, std::vector<std::string> args,
                      io::OutputDir* out);

/// Runs the plot script; returns its exit status. The script prints the files written, or
/// the error ("quadforce: error: ..."). Throws PlotError if Python cannot be started.
int run_plot_command(const PlotOptions& options);

}  // namespace quadforce::cli
