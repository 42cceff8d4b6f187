// quadforce::cli::run, the command-line front end (cli.hpp): parses arguments, loads scenarios
// through the io layer, runs the core simulator, prints metrics and writes the run's files.
// The quadforce executable (quadforce_main.cpp) is a main() that calls it.
#include "quadforce/cli/cli.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "quadforce/cli/analyze_command.hpp"
#include "quadforce/cli/export_command.hpp"
#include "quadforce/cli/plot_command.hpp"
#include "quadforce/cli/sweep_command.hpp"
#include "quadforce/cli/tune_command.hpp"
#include "quadforce/cli/view_command.hpp"
#include "quadforce/control/rotor_replay.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/files.hpp"
#include "quadforce/io/rotor_inputs_csv.hpp"
#include "quadforce/io/run_directory.hpp"
#include "quadforce/io/scenario_schema.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/summary_json.hpp"
#include "quadforce/io/system_memory.hpp"
#include "quadforce/io/trajectory_columns.hpp"
#include "quadforce/io/trajectory_csv.hpp"
#include "quadforce/io/trajectory_npy.hpp"
#include "quadforce/io/run_files.hpp"
#include "quadforce/io/run_mcap.hpp"
#include "quadforce/view/run_view.hpp"

namespace {

using namespace quadforce;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// The metrics table, one row per metric_fields() entry (an absent value prints as none).
void print_metrics(const Scenario& s, const RunSummary& r, double wall_time_s) {
  fmt::print("scenario {}: {:g} s, physics {:g} s, control {:g} s, {} steps\n", s.name,
             s.time.duration_s, s.time.physics_dt_s, s.time.control_dt_s, r.physics_steps);
  const auto row = [](const char* name, const std::string& value) {
    fmt::print("  {:<34} {}\n", name, value);
  };
  row("status", status_name(r.status));
  for (const MetricField& m : metric_fields()) {
    const std::optional<double> v = m.value(r);
    if (m.is_count || !v) {
      row(m.name, v ? fmt::format("{}", static_cast<long long>(*v)) : std::string("none"));
    } else {
      row(m.name, fmt::format("{:.6g} {}", *v, m.unit));
    }
  }
  if (r.status == EpisodeStatus::kDiverged) row("diverged_cause", r.diverged_cause);
  row("wall_time_s", fmt::format("{:.4f} s", wall_time_s));
}

Scenario load(const std::string& name_or_path, const std::vector<std::string>& sets) {
  return io::load_scenario(io::resolve_scenario_source(name_or_path), sets);
}

std::string default_out(const Scenario& s) { return "runs/" + s.name; }

/// Feeds every sample to two sinks: the trajectory file's and the table the logs are made of.
class BothSinks final : public SampleSink {
 public:
  BothSinks(SampleSink& a, SampleSink& b) : a_(a), b_(b) {}
  void on_sample(const Sample& sample) override {
    a_.on_sample(sample);
    b_.on_sample(sample);
  }

 private:
  SampleSink& a_;
  SampleSink& b_;
};

/// The trajectory of a run in the format chosen by --trajectory (csv, npy or none), collected in
/// memory while it runs, and with --log the samples as doubles for the logs (the .npy buffer,
/// kept for them when the trajectory file is not one). Refused before the run when it and the
/// logs made of it at the end cannot fit in memory.
class TrajectoryOutput {
 public:
  TrajectoryOutput(const std::string& format, const Scenario& s, const Simulator& sim,
                   const std::vector<std::string>& logs) {
    const std::size_t samples = io::trajectory_samples(sim.ticks());
    if (format != "csv" && format != "npy" && format != "none") {
      throw std::invalid_argument("--trajectory: expected csv, npy or none, got '" + format + "'");
    }
    const io::TrajectoryLayout layout = io::trajectory_layout(s);
    check_memory(format, s, samples, logs);
    if (format == "csv") {
      csv_.emplace(samples, layout);
    } else if (format == "npy") {
      npy_.emplace(samples, layout);
    }
    if (!logs.empty() && !npy_) {
      table_.emplace(samples, layout);
      if (csv_) both_.emplace(*csv_, *table_);
    }
  }
  SampleSink* sink() {
    if (both_) return &*both_;
    if (csv_) return &*csv_;
    if (npy_) return &*npy_;
    if (table_) return &*table_;
    return nullptr;
  }
  /// The samples as a table (with --log, or --trajectory npy).
  io::TrajectoryTable table() const {
    const io::TrajectoryNpy& npy = npy_ ? *npy_ : *table_;
    return io::trajectory_table(npy.data(), npy.layout());
  }
  /// The file to write (none with --trajectory none); valid while this object is.
  std::optional<io::OutputFileView> file() {
    if (csv_) return io::OutputFileView{kCsv, csv_->view()};
    if (npy_) return io::OutputFileView{kNpy, npy_->file()};
    return std::nullopt;
  }
  /// Trajectory files of an earlier run into the same directory that this one replaces: the
  /// other format's (or both, with none), so that a run directory never holds a trajectory
  /// that its summary.json does not describe.
  std::vector<std::string> superseded() const {
    std::vector<std::string> names;
    if (!csv_) names.emplace_back(kCsv);
    if (!npy_) names.emplace_back(kNpy);
    return names;
  }

 private:
  /// Throws when the trajectory, the table kept for the logs and the logs themselves (built
  /// at the end, while the trajectory is still held) would need more memory than this process
  /// can have: the run would otherwise fail only after much of it, or be killed by the system.
  static std::string joined_logs(const std::vector<std::string>& logs) {
    std::string text;
    for (const std::string& log : logs) text += (text.empty() ? " --log " : ",") + log;
    return text;
  }

  static void check_memory(const std::string& format, const Scenario& s, std::uint64_t samples,
                           const std::vector<std::string>& logs) {
    const auto wants = [&](const char* log) {
      return std::find(logs.begin(), logs.end(), log) != logs.end();
    };
    const io::TrajectoryLayout layout = io::trajectory_layout(s);
    std::vector<std::pair<std::string, std::uint64_t>> parts;
    if (format == "csv") {
      parts.emplace_back("the CSV", io::TrajectoryCsv::memory_bytes(samples, layout));
    }
    if (format == "npy" || !logs.empty()) {
      parts.emplace_back(format == "npy" ? "the NPY" : "the samples kept for the logs",
                         io::TrajectoryNpy::memory_bytes(samples, layout));
    }
    if (wants("mcap")) {
      parts.emplace_back("run.mcap", io::mcap_memory_bytes(samples, s.time.duration_s));
    }
    if (wants("view")) {
      parts.emplace_back("view.html", view::view_memory_bytes(samples, s.time.duration_s, {}));
    }
    std::uint64_t needed = 0;
    std::string listed;
    for (const auto& [what, bytes] : parts) {
      needed += bytes;
      listed += fmt::format("{}{} {}", listed.empty() ? "" : ", ", what,
                            io::describe_bytes(bytes));
    }
    const std::uint64_t usable = io::usable_memory_bytes();
    if (usable == 0 || needed <= usable) return;
    const std::uint64_t coarser = (needed + usable - 1) / usable;  // >= 2
    throw std::runtime_error(fmt::format(
        "--trajectory {}{}: the run of {} samples needs about {} of memory until it ends ({}), "
        "more than the {} this process can use (physical memory, or its cgroup's limit); use "
        "{}{}, or an output.dt at least {} times coarser",
        format, joined_logs(logs), samples,
        io::describe_bytes(needed), listed, io::describe_bytes(usable),
        format == "csv" ? fmt::format("--trajectory npy ({} bytes per sample) or none",
                                      layout.row_bytes())
                        : std::string("--trajectory none"),
        logs.empty() ? "" : " without --log", coarser));
  }

  static constexpr const char* kCsv = io::kTrajectoryCsvFile;
  static constexpr const char* kNpy = io::kTrajectoryNpyFile;
  std::optional<io::TrajectoryCsv> csv_;
  std::optional<io::TrajectoryNpy> npy_;
  std::optional<io::TrajectoryNpy> table_;
  std::optional<BothSinks> both_;
};

/// Publishes the run's files into `out`, which was claimed before the simulation: the
/// trajectory, summary.json, scenario.yaml, and the logs `logs` names ("mcap": run.mcap,
/// "view": view.html). A log of an earlier run into `out` that this one does not write is
/// removed with the other superseded files: it would show that run, not this one.
void write_run(io::OutputDir& out, const Scenario& s, TrajectoryOutput& trajectory,
               const RunSummary& r, double wall_time_s, const std::vector<std::string>& logs) {
  std::vector<std::string> superseded = trajectory.superseded();
  const auto wants = [&](const char* log) {
    return std::find(logs.begin(), logs.end(), log) != logs.end();
  };
  const std::string generator = std::string("quadforce ") + QUADFORCE_VERSION;
  std::string mcap, page;
  if (!logs.empty()) {
    const io::TrajectoryTable table = trajectory.table();
    if (wants("mcap")) mcap = io::run_to_mcap(s, table, generator).bytes;
    if (wants("view")) page = view::run_to_view(s, table, {}, generator).html;
  }
  std::vector<io::OutputFileView> log_files;
  for (const auto& [log, name, bytes] : {std::tuple{"mcap", io::kMcapFile, &mcap},
                                         std::tuple{"view", io::kViewFile, &page}}) {
    if (wants(log)) {
      log_files.push_back({name, *bytes});
    } else {
      superseded.emplace_back(name);
    }
  }
  std::string names;
  for (const std::string& name :
       io::commit_run(out, s, r, wall_time_s, trajectory.file(), log_files, superseded)) {
    names += (names.empty() ? "" : ", ") + name;
  }
  fmt::print("wrote {}{}\n", out.path(""), names);
}

/// Exit status of a run whose files are written but that diverged.
constexpr int kExitDiverged = 3;

/// Prints the metrics and writes the files of a finished run, a diverged one included (its
/// trajectory up to the divergence); a divergence is then reported as an error, exit 3.
int finish_run(io::OutputDir& out_dir, const Scenario& s, TrajectoryOutput& trajectory,
               const BatchRunResult& r, double wall_time_s, const std::vector<std::string>& logs) {
  print_metrics(s, r.summary, wall_time_s);
  write_run(out_dir, s, trajectory, r.summary, wall_time_s, logs);
  if (r.diverged) {
    std::cerr << "quadforce: error: " << r.diverged->what() << " (the files above hold the run "
              << "up to then)\n";
    return kExitDiverged;
  }
  return 0;
}

int cmd_run(const std::string& scenario_arg, const std::vector<std::string>& sets,
            std::string out, const std::string& trajectory_format,
            const std::vector<std::string>& logs) {
  const Scenario s = load(scenario_arg, sets);
  const Simulator sim(s);
  const std::unique_ptr<Controller> controller = controller_registry().make(s);
  TrajectoryOutput trajectory(trajectory_format, s, sim, logs);
  // Claimed before simulating: a bad or busy --out fails now, with nothing written; and a
  // Ctrl-C while it runs leaves nothing either.
  io::OutputDir out_dir(out.empty() ? default_out(s) : out, io::OutputDir::OnSignal::kRemove);
  const auto start = Clock::now();
  const BatchRunResult r = controller_registry().simulate(sim, *controller, trajectory.sink());
  return finish_run(out_dir, s, trajectory, r, seconds_since(start), logs);
}

int cmd_replay(const std::string& inputs, const std::string& scenario_arg,
               const std::vector<std::string>& sets, std::string out,
               const std::string& trajectory_format, const std::vector<std::string>& logs) {
  const Scenario s = load(scenario_arg, sets);
  RotorReplayController replay(io::read_rotor_inputs(inputs));
  const Simulator sim(s);
  TrajectoryOutput trajectory(trajectory_format, s, sim, logs);
  io::OutputDir out_dir(out.empty() ? default_out(s) + "-replay" : out,
                       io::OutputDir::OnSignal::kRemove);
  const auto start = Clock::now();
  const BatchRunResult r = sim.simulate(replay, trajectory.sink());
  return finish_run(out_dir, s, trajectory, r, seconds_since(start), logs);
}

int cmd_bench(const std::string& scenario_arg, const std::vector<std::string>& sets,
              int episodes, int lanes, bool json) {
  const Scenario s = load(scenario_arg, sets);
  // One simulator per lane: batches of `lanes` episodes of a kind with a compiled law, as
  // sweeps run them; another controller kind runs one episode at a time.
  const std::vector<Simulator> sims(static_cast<std::size_t>(lanes), Simulator(s));
  const ControllerRegistry& registry = controller_registry();
  const std::unique_ptr<Controller> controller = registry.make(s);
  const CompiledLaw* law = registry.compiled_law(s.controller_kind);
  if (lanes > 1 && law == nullptr) {
    throw std::runtime_error("bench --lanes " + std::to_string(lanes) + ": controller.kind " +
                             s.controller_kind + " runs one episode at a time (it registers no "
                             "law the engine compiles, engine/compiled_law.hpp); use --lanes 1");
  }
  // A simulator batches with a copy of itself unless its plant cannot use lanes at all.
  if (lanes > 1 && !registry.share_lanes(sims[0], sims[0])) {
    throw std::runtime_error("bench --lanes " + std::to_string(lanes) + ": scenario " + s.name +
                             " cannot run in lanes (its tool is away from the centre of gravity); use --lanes 1");
  }
  long long steps = 0;
  const auto start = Clock::now();
  for (int done = 0; done < episodes;) {
    const std::size_t n = static_cast<std::size_t>(std::min(lanes, episodes - done));
    if (n == 1) {
      const BatchRunResult r = registry.simulate(sims[0], *controller, nullptr);
      if (r.diverged) throw *r.diverged;
      steps += r.summary.physics_steps;
    } else {
      std::vector<const Simulator*> sim_pointers;
      for (std::size_t i = 0; i < n; ++i) sim_pointers.push_back(&sims[i]);
      for (const BatchRunResult& r : law->simulate_lanes(sim_pointers)) {
        if (r.diverged) throw *r.diverged;
        steps += r.summary.physics_steps;
      }
    }
    done += static_cast<int>(n);
  }
  const double wall = seconds_since(start);
  const double rate = double(steps) / wall;
  if (json) {
    nlohmann::ordered_json j;
    j["scenario"] = s.name;
    j["episodes"] = episodes;
    j["lanes"] = lanes;
    j["steps"] = steps;
    j["steps_per_episode"] = steps / episodes;
    j["wall_time_s"] = wall;
    j["wall_time_per_episode_s"] = wall / episodes;
    j["steps_per_second"] = rate;
    fmt::print("{}\n", j.dump(2));
  } else {
    fmt::print("scenario {}: {} episodes of {} physics steps (output off, {} lane{})\n", s.name,
               episodes, steps / episodes, lanes, lanes > 1 ? "s" : "");
    fmt::print("  wall time          {:.4f} s ({:.3f} ms per episode)\n", wall,
               1e3 * wall / episodes);
    fmt::print("  physics steps/s    {:.4g}\n", rate);
  }
  return 0;
}

int cmd_validate(const std::string& file, const std::vector<std::string>& sets, bool print) {
  const Scenario s = load(file, sets);
  const TickPlan ticks = tick_plan(s.time);
  if (print) {
    fmt::print("{}", io::scenario_to_yaml(s));
  } else {
    // The trajectory's size too: `run` refuses one that does not fit in memory.
    const std::uint64_t samples = io::trajectory_samples(ticks);
    fmt::print("{}: ok: scenario {}, {} physics steps, control every {} step(s), output every {} "
               "({} samples: about {} as CSV, {} as NPY)\n",
               file, s.name, ticks.physics_steps, ticks.control_every, ticks.output_every,
               samples,
               io::describe_bytes(io::TrajectoryCsv::memory_bytes(samples, io::trajectory_layout(s))),
               io::describe_bytes(io::TrajectoryNpy::memory_bytes(samples, io::trajectory_layout(s))));
  }
  return 0;
}

int cmd_list() {
  for (const io::BuiltinScenario& b : io::builtin_scenarios()) {
    const Scenario s = io::load_scenario(*io::builtin_source(b.name));
    fmt::print("{:<18} {}\n", b.name, s.description);
  }
  return 0;
}

}  // namespace

int quadforce::cli::run(int argc, char** argv) {
  CLI::App app{"quadforce: simulate and control a quadrotor in contact with a ceiling"};
  app.set_version_flag("--version", std::string("quadforce ") + QUADFORCE_VERSION);
  app.require_subcommand(1);

  std::string scenario_arg;
  std::vector<std::string> sets;
  std::string out;
  std::string inputs;
  std::string trajectory_format = "csv";
  std::vector<std::string> logs;
  int episodes = 10;
  int lanes = 1;
  bool json = false;
  bool print = false;
  const char* set_help = "Override a scenario value, e.g. --set vehicle.mass=1.2 (value as YAML)";
  // One key=value per --set, repeatable, so that a positional after it stays positional.
  const auto add_set = [&](CLI::App* sub) {
    sub->add_option("--set", sets, set_help)->expected(1)->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  };
  const char* scenario_help = "Built-in scenario name (see `quadforce list`) or YAML file";
  const auto add_trajectory = [&](CLI::App* sub) {
    sub->add_option("--trajectory", trajectory_format,
                    "Trajectory file: csv (trajectory.csv, text), npy (trajectory.npy, NumPy "
                    "binary, the same doubles) or none (no trajectory file)")
        ->type_name("FORMAT")
        ->default_str("csv")
        ->check(CLI::IsMember({"csv", "npy", "none"}));
    sub->add_option("--log", logs,
                    "Also write the run as logs: mcap (run.mcap, an MCAP file for Foxglove, as "
                    "`export` writes it), view (view.html, the 3D replay page of `view`); "
                    "e.g. --log mcap,view")
        ->type_name("LOG[,LOG]")
        ->delimiter(',')
        ->check(CLI::IsMember({"mcap", "view"}));
  };

  CLI::App* run = app.add_subcommand("run", "Run a scenario; print metrics; write trajectory.csv "
                                            "(or .npy), summary.json and the resolved "
                                            "scenario.yaml");
  run->add_option("scenario", scenario_arg, scenario_help)->required();
  add_set(run);
  run->add_option("--out", out, "Output directory (default runs/NAME)");
  add_trajectory(run);

  CLI::App* list = app.add_subcommand("list", "List the built-in scenarios");

  CLI::App* validate = app.add_subcommand("validate", "Check a scenario file without running it");
  validate->add_option("scenario", scenario_arg, scenario_help)->required();
  add_set(validate);
  validate->add_flag("--print", print, "Print the fully resolved scenario");

  bool markdown = false;
  CLI::App* schema = app.add_subcommand(
      "schema", "Print every scenario key with its type, unit, default, accepted values and meaning");
  schema->add_flag("--markdown", markdown,
                   "Print the Markdown tables of docs/scenario-format.md (with their markers)");

  CLI::App* replay = app.add_subcommand(
      "replay", "Open loop: drive the rotors from a CSV t,F_F,F_B,F_R,F_L (s, N)");
  replay->add_option("--inputs", inputs, "Rotor force CSV, each row held until the next")
      ->required();
  replay->add_option("scenario", scenario_arg, scenario_help)->default_val("paper-force");
  add_set(replay);
  replay->add_option("--out", out, "Output directory (default runs/NAME-replay)");
  add_trajectory(replay);

  CLI::App* bench = app.add_subcommand("bench", "Time whole episodes with output off");
  bench->add_option("scenario", scenario_arg, scenario_help)->required();
  bench->add_option("--episodes", episodes, "Number of episodes")->check(CLI::PositiveNumber);
  bench->add_option("--lanes", lanes,
                    "Episodes run at once, their physics in SIMD lanes as in sweeps: 1 or 4")
      ->check(CLI::IsMember({1, 4}));
  add_set(bench);
  bench->add_flag("--json", json, "Print one JSON object");

  quadforce::cli::AnalyzeOptions analyze_options;
  CLI::App* analyze = quadforce::cli::add_analyze_command(app, analyze_options);
  quadforce::cli::ExportOptions export_options;
  CLI::App* export_cmd = quadforce::cli::add_export_command(app, export_options);
  quadforce::cli::PlotOptions plot_options;
  CLI::App* plot = quadforce::cli::add_plot_command(app, plot_options);
  quadforce::cli::SweepOptions sweep_options;
  CLI::App* sweep = quadforce::cli::add_sweep_command(app, sweep_options);
  quadforce::cli::SweepMergeOptions merge_options;
  CLI::App* sweep_merge = quadforce::cli::add_sweep_merge_command(app, merge_options);
  quadforce::cli::TuneOptions tune_options;
  CLI::App* tune = quadforce::cli::add_tune_command(app, tune_options);
  quadforce::cli::ViewOptions view_options;
  CLI::App* view = quadforce::cli::add_view_command(app, view_options);

  CLI11_PARSE(app, argc, argv);

  try {
    if (run->parsed()) return cmd_run(scenario_arg, sets, out, trajectory_format, logs);
    if (list->parsed()) return cmd_list();
    if (validate->parsed()) return cmd_validate(scenario_arg, sets, print);
    if (schema->parsed()) {
      fmt::print("{}", markdown ? io::schema_markdown() : io::schema_text());
      return 0;
    }
    if (replay->parsed()) {
      return cmd_replay(inputs, scenario_arg, sets, out, trajectory_format, logs);
    }
    if (bench->parsed()) return cmd_bench(scenario_arg, sets, episodes, lanes, json);
    if (analyze->parsed()) return quadforce::cli::run_analyze_command(analyze_options);
    if (export_cmd->parsed()) return quadforce::cli::run_export_command(export_options);
    if (plot->parsed()) return quadforce::cli::run_plot_command(plot_options);
    if (sweep->parsed()) return quadforce::cli::run_sweep_command(sweep_options);
    if (sweep_merge->parsed()) return quadforce::cli::run_sweep_merge_command(merge_options);
    if (tune->parsed()) return quadforce::cli::run_tune_command(tune_options);
    if (view->parsed()) return quadforce::cli::run_view_command(view_options);
  } catch (const std::bad_alloc&) {
    // Work that can be sized beforehand is refused before it starts (the memory checks of
    // run, sweep and the logs); what is left is a system out of memory for another reason.
    std::cerr << "quadforce: error: out of memory: the system could not give this command the "
                 "memory it asked for; make the work smaller (a coarser output.dt, "
                 "--trajectory none, fewer runs at once) or free memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "quadforce: error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
