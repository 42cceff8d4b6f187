#include "quadforce/cli/plot_command.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <optional>
#include <string_view>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "quadforce/cli/plot_script.hpp"
#include "quadforce/io/files.hpp"
#include "quadforce/io/input_limits.hpp"
#include "quadforce/io/run_files.hpp"
#include "quadforce/sweep/sweep_file.hpp"

extern char** environ;

namespace quadforce::cli {

namespace {

constexpr const char* kAdvice =
    "quadforce plot needs Python 3 with matplotlib: install Debian's python3-matplotlib "
    "(scripts/install-deps.sh does it), or set QUADFORCE_PYTHON";

/// The script's arguments: options first, in the --name=value form (values may start with
/// '-'), then "--" and the run directories (which may too). With `staging`, the script writes
/// the figures there and this process publishes them.
std::vector<std::string> script_arguments(const PlotOptions& o, const io::OutputDir* staging) {
  std::vector<std::string> args;
  if (!o.out.empty()) args.push_back("--out=" + o.out);
  if (staging != nullptr) args.push_back("--stage=" + staging->staging_path());
  for (const std::string& label : o.labels) args.push_back("--label=" + label);
  // Given empty, still passed: the script says what it expected.
  if (o.figures) args.push_back("--figures=" + *o.figures);
  if (o.formats) args.push_back("--format=" + *o.formats);
  if (o.no_title) args.emplace_back("--no-title");
  // Shortest round-trip text of the double: the script reads the same value.
  if (o.width_in) args.push_back(fmt::format("--width-in={}", *o.width_in));
  if (o.height_in) args.push_back(fmt::format("--height-in={}", *o.height_in));
  if (o.font_pt) args.push_back(fmt::format("--font-size={}", *o.font_pt));
  if (!o.x.empty()) args.push_back("--x=" + o.x);
  if (!o.y.empty()) args.push_back("--y=" + o.y);
  for (const std::string& metric : o.metrics) args.push_back("--metric=" + metric);
  args.emplace_back("--");
  args.insert(args.end(), o.run_dirs.begin(), o.run_dirs.end());
  return args;
}

/// This process's environment, plus QUADFORCE_PLOT_PYTHON: the interpreter as chosen here, so
/// that the script's messages name it (a wrapper script shows as itself, not its target).
std::vector<std::string> child_environment(const std::string& interpreter) {
  constexpr std::string_view kKey = "QUADFORCE_PLOT_PYTHON=";
  std::vector<std::string> env;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    if (std::string_view(*e).substr(0, kKey.size()) != kKey) env.emplace_back(*e);
  }
  env.push_back(std::string(kKey) + interpreter);
  return env;
}

std::vector<char*> c_strings(std::vector<std::string>& strings) {
  std::vector<char*> pointers;
  pointers.reserve(strings.size() + 1);
  for (std::string& s : strings) pointers.push_back(s.data());
  pointers.push_back(nullptr);
  return pointers;
}

/// SIGINT and SIGQUIT ignored here for its lifetime, and spawn attributes that give a child
/// their default actions.
class SignalsIgnoredWhileWaiting {
 public:
  SignalsIgnoredWhileWaiting() {
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    ::sigaction(SIGINT, &ignore, &interrupt_);
    ::sigaction(SIGQUIT, &ignore, &quit_);
    ::posix_spawnattr_init(&attr_);
    sigset_t defaults;
    sigemptyset(&defaults);
    sigaddset(&defaults, SIGINT);
    sigaddset(&defaults, SIGQUIT);
    ::posix_spawnattr_setsigdefault(&attr_, &defaults);
    ::posix_spawnattr_setflags(&attr_, POSIX_SPAWN_SETSIGDEF);
  }
  SignalsIgnoredWhileWaiting(const SignalsIgnoredWhileWaiting&) = delete;
  SignalsIgnoredWhileWaiting& operator=(const SignalsIgnoredWhileWaiting&) = delete;
  ~SignalsIgnoredWhileWaiting() {
    ::posix_spawnattr_destroy(&attr_);
    ::sigaction(SIGINT, &interrupt_, nullptr);
    ::sigaction(SIGQUIT, &quit_, nullptr);
  }
  const posix_spawnattr_t* attr() const { return &attr_; }

 private:
  struct sigaction interrupt_ {};
  struct sigaction quit_ {};
  posix_spawnattr_t attr_{};
};

/// A check of a size option: a finite number above zero, said in `unit` otherwise.
CLI::Validator positive(const std::string& unit) {
  return CLI::Validator(
      [unit](std::string& text) -> std::string {
        double value = 0.0;
        const bool number = CLI::detail::lexical_cast(text, value);
        if (number && std::isfinite(value) && value > 0.0) return {};
        return fmt::format("expected a positive number of {}, got '{}'", unit, text);
      },
      "POSITIVE");
}

}  // namespace

CLI::App* add_plot_command(CLI::App& app, PlotOptions& options) {
  CLI::App* plot = app.add_subcommand(
      "plot", "Draw the figures of runs (the paper's Fig. 5 and 6 a-c), or the maps of a sweep, "
              "as PNG and SVG; needs Python 3 with matplotlib");
  plot->add_option("RUN_DIR", options.run_dirs,
                   "Run directories written by `quadforce run` (trajectory.csv or trajectory.npy, "
                   "summary.json); several are overlaid. Or one sweep directory written by "
                   "`quadforce sweep` (results.csv, sweep.yaml), with --x and --metric")
      ->required();
  plot->add_option("--out", options.out,
                   "Output directory (default: the run directory; required with several runs)")
      ->type_name("DIR");
  // One name per --label, repeatable, so that a run directory after it stays positional.
  plot->add_option("--label", options.labels,
                   "Legend name of the next run, in order (default: the directory's name)")
      ->type_name("NAME")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  plot->add_option("--figures", options.figures,
                   "Run directories: the figures to draw, comma-separated file stems (fig5_altitude,"
                   "fig6a_force,...); default: every figure that carries information for the runs "
                   "(the others are skipped, and named on stdout)")
      ->type_name("NAMES");
  plot->add_option("--format", options.formats,
                   "Run directories: file formats, comma-separated, of png, svg, pdf (default: "
                   "png,svg)")
      ->type_name("FORMATS");
  plot->add_flag("--no-title", options.no_title,
                 "Run directories: no title on the figures (a paper's caption names them)");
  plot->add_option("--width-in", options.width_in,
                   "Run directories: figure width in inches, e.g. 3.5 for a column (default: 6.4, "
                   "7.8 with several runs)")
      ->type_name("W")
      ->check(positive("inches"));
  plot->add_option("--height-in", options.height_in,
                   "Run directories: figure height in inches (default: 3.8, 5.4 with two panels)")
      ->type_name("H")
      ->check(positive("inches"));
  plot->add_option("--font-size", options.font_pt,
                   "Run directories: base font size in points, the others in proportion (default: "
                   "10)")
      ->type_name("PT")
      ->check(positive("points"));
  plot->add_option("--x", options.x, "Sweep directory: the swept param along x")
      ->type_name("KEY");
  plot->add_option("--y", options.y,
                   "Sweep directory: the swept param along y (a heatmap; without it a line plot)")
      ->type_name("KEY");
  plot->add_option("--metric", options.metrics,
                   "Sweep directory: a column of results.csv to draw; repeatable, one figure each")
      ->type_name("NAME")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  plot->footer(
      "A run directory: writes fig5_altitude, fig6a_force, fig6b_altitude_zoom and fig6c_yaw "
      "(a figure with nothing to show is skipped unless named in --figures). "
      "A sweep directory: writes map_METRIC__X__Y (with --y: a heatmap, each run's status "
      "hatched, log axes where the sweep's range was :log) or line_METRIC__X (without --y). "
      "Each as .png (150 dpi) and .svg (runs: --format). Python: $QUADFORCE_PYTHON, else /usr/bin/python3, else "
      "python3 from PATH.");
  return plot;
}

std::string plot_interpreter() {
  if (const char* chosen = std::getenv("QUADFORCE_PYTHON"); chosen != nullptr && *chosen) {
    return chosen;
  }
  if (::access("/usr/bin/python3", X_OK) == 0) return "/usr/bin/python3";
  return "python3";
}

/// The directory the figures go to, if it can be claimed before drawing: --out, or the one
/// run directory if it exists (if not, the script reports it, and nothing is created).
std::optional<std::string> figures_directory(const PlotOptions& o) {
  if (!o.out.empty()) return o.out;
  std::error_code ec;
  if (o.run_dirs.size() == 1 && std::filesystem::is_directory(o.run_dirs[0], ec)) {
    return o.run_dirs[0];
  }
  return std::nullopt;  // several runs without --out: the script says so
}

bool is_sweep_directory(const std::string& dir) {
  std::error_code ec;
  return std::filesystem::is_directory(dir, ec) &&
         std::filesystem::exists(std::filesystem::path(dir) / "sweep.yaml", ec);
}

/// Refuses options that do not fit the directories: the sweep options on runs, or a sweep
/// without them. Returns whether this is a sweep's map.
bool check_plot_kind(const PlotOptions& o) {
  const bool sweep_options = !o.x.empty() || !o.y.empty() || !o.metrics.empty();
  const bool sweep = o.run_dirs.size() == 1 && is_sweep_directory(o.run_dirs[0]);
  if (sweep) {
    if (o.x.empty() || o.metrics.empty()) {
      throw std::invalid_argument(fmt::format(
          "{} is a sweep directory (sweep.yaml): give --x KEY (a swept param), optionally --y "
          "KEY, and --metric NAME (a column of its results.csv)",
          o.run_dirs[0]));
    }
    if (!o.labels.empty()) {
      throw std::invalid_argument("--label names overlaid runs; a sweep's map has none");
    }
    if (o.figures || o.formats || o.no_title || o.width_in || o.height_in ||
        o.font_pt) {
      throw std::invalid_argument(
          "--figures, --format, --no-title, --width-in, --height-in and --font-size shape the "
          "figures of runs; a sweep's map (" + o.run_dirs[0] + ") takes none of them");
    }
    return true;
  }
  if (sweep_options) {
    for (const std::string& dir : o.run_dirs) {
      if (is_sweep_directory(dir)) {
        throw std::invalid_argument(fmt::format(
            "{} is a sweep directory: plot one sweep at a time, without run directories", dir));
      }
    }
    throw std::invalid_argument(fmt::format(
        "--x, --y and --metric draw a sweep directory (sweep.yaml and results.csv, written by "
        "`quadforce sweep`); {} is not one",
        o.run_dirs.size() == 1 ? o.run_dirs[0] : "none of the directories given"));
  }
  return false;
}

namespace {

/// The commits of the directories to draw, each checked as docs/outputs.md tells a reader:
/// its manifest present and true to its files, listing what the script reads; and a sweep's
/// results.csv the one its sweep.yaml vouches for (CRC-32 and rows, as sweep-merge checks). A
/// path that is not a directory is left to the script, which says what it expected.
std::vector<std::string> checked_inputs(const PlotOptions& o, bool sweep) {
  std::vector<std::string> commits;
  for (const std::string& dir : o.run_dirs) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) {
      commits.emplace_back();
      continue;
    }
    if (sweep) {
      const io::OutputManifest m = io::read_checked_manifest(dir, {"sweep.yaml", "results.csv"});
      const std::string yaml_path = dir + "/sweep.yaml";
      const sweep::SweepFile file = sweep::read_sweep_file(
          io::read_text_file(yaml_path, io::kMaxYamlFileBytes, "sweep file"), yaml_path);
      const std::string csv = io::read_text_file(dir + "/results.csv",
                                                 io::kMaxTrajectoryFileBytes, "results file");
      sweep::check_results_record(file.results, csv, dir, /*rows=*/true);
      commits.push_back(m.commit);
      continue;
    }
    const io::OutputManifest m = io::read_checked_manifest(dir, {"summary.json"});
    io::listed_trajectory(m, dir);
    commits.push_back(m.commit);
  }
  return commits;
}

}  // namespace

int run_plot_command(const PlotOptions& options) {
  const bool sweep = check_plot_kind(options);
  // Claimed before Python starts, so that a bad or busy --out fails before the drawing; the
  // figures are staged inside it and published only if the script succeeds.
  std::optional<io::OutputDir> out;
  if (const std::optional<std::string> dir = figures_directory(options)) out.emplace(*dir);
  const std::vector<std::string> commits = checked_inputs(options, sweep);
  // After the script has read them: the same commits, or a writer replaced a run meanwhile
  // (under the lock of `out` only when the figures go into the run's own directory).
  const auto same_inputs = [&] {
    for (std::size_t i = 0; i < commits.size(); ++i) {
      if (commits[i].empty()) continue;
      const std::optional<io::OutputManifest> now = io::read_output_manifest(options.run_dirs[i]);
      if (!now || now->commit != commits[i]) {
        throw PlotError(fmt::format("{}: was rewritten while it was drawn (another quadforce "
                                    "process wrote into it); draw it again when that is done",
                                    options.run_dirs[i]));
      }
    }
  };
  return run_python_script(sweep ? sweep_plot_script() : plot_script(),
                           script_arguments(options, out ? &*out : nullptr),
                           out ? &*out : nullptr, same_inputs);
}

int run_python_script(std::string_view script, std::vector<std::string> args,
                      io::OutputDir* out, const std::function<void()>& before_publish) {
  const std::string interpreter = plot_interpreter();
  std::vector<std::string> argv{interpreter, "-c", std::string(script)};
  for (std::string& a : args) argv.push_back(std::move(a));
  std::vector<std::string> env = child_environment(interpreter);
  std::vector<char*> argv_c = c_strings(argv);
  std::vector<char*> env_c = c_strings(env);

  std::cout.flush();
  std::fflush(nullptr);
  // As system() does: while the script draws, a Ctrl-C (sent to both) stops the script, and
  // this process, which ignores it meanwhile, then removes the staged figures. The script
  // gets the default actions back.
  SignalsIgnoredWhileWaiting ignored;
  pid_t pid = 0;
  // A bare name is looked up in PATH; a path (with a '/') is run as it is.
  const bool search = interpreter.find('/') == std::string::npos;
  const int failed = search ? ::posix_spawnp(&pid, interpreter.c_str(), nullptr, ignored.attr(),
                                             argv_c.data(), env_c.data())
                            : ::posix_spawn(&pid, interpreter.c_str(), nullptr, ignored.attr(),
                                            argv_c.data(), env_c.data());
  if (failed != 0) {
    const char* chosen = std::getenv("QUADFORCE_PYTHON");
    const char* origin = chosen != nullptr && *chosen != '\0' ? " (QUADFORCE_PYTHON)"
                         : search                            ? " (from PATH)"
                                                             : "";
    throw PlotError(fmt::format("cannot start {}{}: {}. {}", interpreter, origin,
                                std::strerror(failed), kAdvice));
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) == -1) {
    if (errno != EINTR) {
      throw PlotError(fmt::format("waiting for {}: {}", interpreter, std::strerror(errno)));
    }
  }
  if (WIFEXITED(status)) {
    if (WEXITSTATUS(status) != 0) return WEXITSTATUS(status);
    if (before_publish) before_publish();
    if (!out) return 0;
    // Added to the manifest: the figures belong with the run they were drawn from.
    for (const std::string& name : out->commit_staged({}, io::OutputDir::Manifest::kAdd)) {
      fmt::print("wrote {}\n", out->path(name));
    }
    return 0;
  }
  if (WIFSIGNALED(status)) {
    throw PlotError(fmt::format("{} was stopped by signal {} ({})", interpreter, WTERMSIG(status),
                                ::strsignal(WTERMSIG(status))));
  }
  return 1;
}

}  // namespace quadforce::cli
