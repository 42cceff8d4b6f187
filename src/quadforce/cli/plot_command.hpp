// `quadforce plot`: the figures of runs (the paper's Fig. 5 and Fig. 6 a-c), drawn by the
// embedded tools/plot_runs.py, or the maps of a sweep directory (heatmaps and lines of
// results.csv's metrics over the swept params), drawn by tools/plot_sweep.py; in a Python 3 with
// matplotlib.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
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
  // Run directories only (the figures of runs):
  /// Comma-separated figure stems to draw; unset: every figure that carries information.
  std::optional<std::string> figures;
  std::optional<std::string> formats;  ///< comma-separated file formats; unset: png,svg
  bool no_title = false;           ///< no title on the figures
  std::optional<double> width_in;  ///< figure width (inch); unset: the script's default
  std::optional<double> height_in;  ///< figure height (inch); unset: the script's default
  std::optional<double> font_pt;    ///< base font size (point); unset: the script's default
  // A sweep directory (sweep.yaml and results.csv) only:
  std::string x;                     ///< the swept param along x
  std::string y;                     ///< the swept param along y (a heatmap); empty: a line plot
  std::vector<std::string> metrics;  ///< results.csv's columns to draw, one figure each
};

/// Whether `dir` is a sweep directory: a directory holding sweep.yaml (written by `quadforce
/// sweep`, beside its results.csv).
bool is_sweep_directory(const std::string& dir);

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
/// are published into it (added to its manifest) and named on stdout, after `before_publish`
/// (which may throw to publish nothing). Throws PlotError if Python cannot be started or is
/// stopped by a signal.
int run_python_script(std::string_view script, std::vector<std::string> args,
                      io::OutputDir* out, const std::function<void()>& before_publish = {});

/// Runs the plot script (plot_sweep.py for a sweep directory); returns its exit status. Throws
/// std::invalid_argument for options that do not fit the directory (--x on a run directory,
/// a sweep directory without --x and --metric). The script prints the files written, or
/// the error ("quadforce: error: ..."). Throws PlotError if Python cannot be started.
int run_plot_command(const PlotOptions& options);

}  // namespace quadforce::cli
