// The texts of the Python scripts in tools/, compiled into the binary (cmake/embed_text.cmake,
// quadforce_embed_script in src/quadforce/cli/CMakeLists.txt). Each is tools/plot_common.py
// (what the scripts share) followed by the script: one self-contained program.
#pragma once

#include <string_view>

namespace quadforce::cli {

/// tools/plot_runs.py, run by `quadforce plot` as `PYTHON -c <script> ARGS...`.
std::string_view plot_script();
/// tools/plot_tune.py, run by `quadforce tune` for convergence.png and .svg.
std::string_view tune_plot_script();

/// tools/plot_sweep.py, run by `quadforce plot SWEEP_DIR` the same way.
std::string_view sweep_plot_script();

}  // namespace quadforce::cli
