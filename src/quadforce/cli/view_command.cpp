// `quadforce view` (view_command.hpp).
#include "quadforce/cli/view_command.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "quadforce/io/files.hpp"
#include "quadforce/view/run_view.hpp"

namespace quadforce::cli {

CLI::App* add_view_command(CLI::App& app, ViewOptions& o) {
  CLI::App* sub = app.add_subcommand(
      "view", "Write a finished run as one HTML page that opens offline in a browser: a 3D "
              "replay (rotors and thrust, tool, surface, contact force, trace) beside the force "
              "and altitude plots");
  sub->add_option("run_dir", o.run_dir, "Run directory (scenario.yaml and trajectory.npy or .csv)")
      ->required();
  sub->add_option("--out", o.out, "Output file (default RUN_DIR/view.html)");
  sub->add_option("--replay-rate-hz", o.replay_rate_hz,
                  "Samples per second of the 3D replay (the plots keep every sample)")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](const std::string& text) {
            const double hz = std::strtod(text.c_str(), nullptr);
            return hz > 0.0 && std::isfinite(hz)
                       ? std::string()
                       : "expected a positive number of Hz, found " + text;
          },
          "HZ > 0", "positive"));
  return sub;
}

int run_view_command(const ViewOptions& o) {
  io::RunDirFile file(o.run_dir, "view.html", o.out);
  view::ViewOptions options;
  options.replay_rate_hz = o.replay_rate_hz;
  const view::RunView page =
      view::run_dir_to_view(o.run_dir, options, std::string("quadforce ") + QUADFORCE_VERSION);
  const std::string written = file.write(page.html);
  fmt::print("wrote {} ({} bytes): {} replay samples, {} plot samples\n", written,
             page.html.size(), page.replay_rows, page.plot_rows);
  return 0;
}

}  // namespace quadforce::cli
