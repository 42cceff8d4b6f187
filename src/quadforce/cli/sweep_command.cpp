#include "quadforce/cli/sweep_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include <signal.h>
#include <unistd.h>

#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/files.hpp"
#include "quadforce/io/input_limits.hpp"
#include "quadforce/io/yaml_bounded.hpp"
#include "quadforce/sweep/compare.hpp"
#include "quadforce/sweep/journal.hpp"
#include "quadforce/sweep/merge.hpp"
#include "quadforce/sweep/sweep.hpp"
#include "quadforce/sweep/sweep_file.hpp"

namespace quadforce::cli {
namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler sets an atomic<bool>");
std::atomic<bool> g_stop{false};
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_stop_signal(int signal) {
  g_signal = signal;
  g_stop.store(true);
}

/// SIGINT and SIGTERM stop the sweep (no new runs start) while it runs. SA_RESETHAND: a second
/// signal has its default effect, so a second Ctrl-C ends the process at once.
class StopSignals {
 public:
  StopSignals() {
    g_stop = false;
    g_signal = 0;
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = static_cast<int>(SA_RESETHAND);
    for (std::size_t i = 0; i < kSignals.size(); ++i) ::sigaction(kSignals[i], &action, &old_[i]);
  }
  ~StopSignals() {
    for (std::size_t i = 0; i < kSignals.size(); ++i) ::sigaction(kSignals[i], &old_[i], nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  static constexpr std::array<int, 2> kSignals{SIGINT, SIGTERM};
  std::array<struct sigaction, 2> old_{};
};

std::string clock_text(double seconds) {
  // Clamped before the cast (which is undefined for a value that does not fit): 10^7 h at most.
  const auto s = static_cast<long long>(std::clamp(seconds, 0.0, 3.6e10) + 0.5);
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
  return fmt::format("{}:{:02}", s / 60, s % 60);
}

/// One line on stderr, redrawn in place, only when stderr is a terminal.
class ProgressLine {
 public:
  /// `kept`: runs done before this process (a resumed sweep), not counted in the rate.
  explicit ProgressLine(std::size_t kept)
      : enabled_(::isatty(STDERR_FILENO) == 1), kept_(kept), start_(Clock::now()) {}

  void update(std::size_t done, std::size_t total) {
    if (!enabled_) return;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const double rate =
        elapsed > 0.0 ? static_cast<double>(done - std::min(done, kept_)) / elapsed : 0.0;
    constexpr std::size_t kWidth = 24;
    const std::size_t filled = total == 0 ? kWidth : done * kWidth / total;
    std::string line =
        fmt::format("\r{}/{} [{}{}] {:.1f} runs/s", done, total, std::string(filled, '#'),
                    std::string(kWidth - filled, '.'), rate);
    if (g_stop) {
      line += "  stopping: the runs in progress finish";
    } else if (rate > 0.0 && done < total) {
      line += "  " + clock_text(static_cast<double>(total - done) / rate) + " left";
    }
    std::fputs((line + "\x1b[K").c_str(), stderr);
    std::fflush(stderr);
  }

  void clear() {
    if (!enabled_) return;
    std::fputs("\r\x1b[K", stderr);
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  std::size_t kept_;
  Clock::time_point start_;
};

bool given(const CLI::Option* option) { return option != nullptr && option->count() > 0; }

/// The sweep to run: from a sweep file as it is, or built from a scenario and the options.
sweep::SweepDefinition definition(const SweepOptions& o) {
  std::optional<std::string> text;
  if (!io::builtin_source(o.source) && fs::is_regular_file(o.source)) {
    text = io::read_text_file(o.source, io::kMaxYamlFileBytes, "scenario or sweep file");
  }
  sweep::SweepDefinition d;
  if (text && sweep::is_sweep_file(*text)) {
    if (!o.params.empty() || !o.sets.empty() || given(o.samples_option) || given(o.seed_option)) {
      throw sweep::SweepError(fmt::format(
          "{} is a sweep file, resolved already: --param, --set, --samples and --seed cannot "
          "change it (sweep a scenario file with them instead)",
          o.source));
    }
    d = sweep::parse_sweep_yaml(*text, o.source);
    if (given(o.shard_option)) {
      if (d.shard) {
        throw sweep::SweepError(fmt::format("--shard {}: {} is shard {} of a sweep already",
                                            o.shard, o.source, d.shard->text()));
      }
      d.shard = sweep::parse_shard(o.shard, "--shard " + o.shard);
    }
    return d;
  }
  if (o.params.empty()) {
    // A file that does not parse (a second document, too deep...) may be a damaged sweep file:
    // its own error says more than the missing --param.
    if (text) {
      try {
        io::parse_yaml_bounded(*text, o.source);
      } catch (const io::YamlInputError& e) {
        throw sweep::SweepError(e.what());
      }
    }
    throw sweep::SweepError("a sweep needs at least one --param key.path=SPEC");
  }
  // Every option is checked before the scenario is read.
  for (const std::string& p : o.params) d.params.push_back(sweep::parse_param(p));
  if (given(o.samples_option)) {
    if (!d.has_random()) {
      throw sweep::SweepError(fmt::format(
          "--samples {}: only with a random param (uniform:lo:hi, loguniform:lo:hi or "
          "normal:mean:sd); a grid runs each point once",
          o.samples));
    }
    d.samples = sweep::parse_count(o.samples, 1, sweep::kMaxRuns, "--samples " + o.samples);
  }
  if (given(o.seed_option)) {
    d.seed = sweep::parse_count(o.seed, 0, UINT64_MAX, "--seed " + o.seed);
  }
  if (given(o.shard_option)) d.shard = sweep::parse_shard(o.shard, "--shard " + o.shard);
  d.base = sweep::BaseScenario::from(io::resolve_scenario_source(o.source), o.sets);
  return d;
}

}  // namespace

CLI::App* add_sweep_command(CLI::App& app, SweepOptions& o) {
  CLI::App* sub = app.add_subcommand(
      "sweep",
      "Run a scenario over swept values on a pool of threads; write results.csv (one "
      "row of metrics per run) and sweep.yaml (to repeat it)");
  sub->add_option("scenario", o.source,
                  "Built-in scenario name, YAML scenario file, or a sweep.yaml to repeat")
      ->required();
  // One value per option, repeatable, so that a positional after it stays positional.
  const auto repeated = [&](const char* name, std::vector<std::string>& into, const char* type,
                            const char* help) {
    sub->add_option(name, into, help)
        ->type_name(type)
        ->expected(1)
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  };
  repeated("--param", o.params, "KEY=SPEC",
           "A swept key: SPEC is a list a,b,c, a range start:stop:count[:log], uniform:lo:hi, "
           "loguniform:lo:hi or normal:mean:sd (repeatable; lists and ranges form a grid, the "
           "first varying slowest)");
  repeated("--set", o.sets, "KEY=VALUE",
           "Override a value of the base scenario for every run, e.g. --set duration=10");
  o.samples_option = sub->add_option("--samples", o.samples,
                                     "Draws of the random params per grid point (default 1)")
                         ->type_name("M");
  o.seed_option =
      sub->add_option("--seed", o.seed, "Seed of the random draws (default 0)")->type_name("S");
  o.threads_option = sub->add_option("--threads", o.threads,
                                     "Worker threads (default: the CPUs this process may use)")
                         ->type_name("N");
  o.shard_option =
      sub->add_option("--shard", o.shard, "Run only the runs with index % N == i (see sweep-merge)")
          ->type_name("i/N");
  sub->add_option("--out", o.out, "Output directory (default runs/sweep-NAME)")->type_name("DIR");
  sub->add_flag("--allow-rejected", o.allow_rejected,
                "Make runs whose values the scenario refuses rejected rows (with the message) "
                "instead of stopping the sweep before its first run");
  sub->add_flag("--resume", o.resume,
                "Continue the interrupted sweep in the output directory from its finished rows "
                "(the same command, checked against it); without one, run the sweep");
  sub->footer(
      "Examples:\n"
      "  quadforce sweep paper-force --param environment.surface.stiffness=500:5000:10 "
      "--set duration=30\n"
      "  quadforce sweep paper-force --param vehicle.mass=uniform:0.9:1.1 --samples 100 --seed 7\n"
      "  quadforce sweep paper-force --param environment.surface.stiffness=loguniform:100:100000 "
      "--samples 100\n"
      "  quadforce sweep runs/sweep-paper-force/sweep.yaml --out again   # the same results.csv\n"
      "  quadforce sweep ... --resume   # after Ctrl-C, SIGTERM or a kill: the same command\n"
      "Finished rows go to DIR/results.partial.csv as they finish; results.csv appears when every "
      "run is done. Ctrl-C stops starting runs and lets the running ones finish (exit 130). "
      "Format: docs/sweeps.md.");
  return sub;
}

CLI::App* add_sweep_merge_command(CLI::App& app, SweepMergeOptions& o) {
  CLI::App* sub =
      app.add_subcommand("sweep-merge",
                         "Merge the output directories of the shards of one sweep (--shard i/N) "
                         "into the results.csv of the whole sweep");
  sub->add_option("DIR", o.dirs, "The shards' output directories, in any order")->required();
  sub->add_option("--out", o.out, "Output directory of the merged sweep")
      ->type_name("DIR")
      ->required();
  return sub;
}

namespace {

/// Counts of the rows' statuses, indexed by sweep::RunStatus.
std::array<std::size_t, sweep::kRunStatusCount> status_counts(std::string_view csv_text) {
  std::array<std::size_t, sweep::kRunStatusCount> counts{};
  std::vector<std::string_view> records = sweep::csv_records(csv_text);
  for (std::size_t i = 1; i < records.size(); ++i) {
    if (const auto status = sweep::status_of_record(records[i])) {
      ++counts[static_cast<std::size_t>(*status)];
    }
  }
  return counts;
}

/// A sweep file in the output directory, read (nullopt when there is none).
std::optional<sweep::SweepFile> sweep_file_in(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  return sweep::read_sweep_file(
      io::read_text_file(path.string(), io::kMaxYamlFileBytes, "sweep file"), path.string());
}

/// What the output directory says of this sweep before it runs: the rows to keep from an
/// unfinished sweep of the same definition (with --resume), whether the sweep is complete there
/// already (with --resume), or nothing.
struct Start {
  sweep::KeptRows kept;
  /// The journal's sweep when the command spells the same sweep otherwise: the rest then runs
  /// exactly what the first part ran (the same sweep.yaml, the same messages).
  std::optional<sweep::SweepPlan> disk_plan;
  bool complete_already = false;
};

Start inspect(const sweep::SweepPlan& plan, const sweep::Journal& journal, bool resume) {
  Start start;
  start.kept.text = sweep::results_csv_header(plan.definition());
  const std::string& out = journal.dir();
  if (const std::optional<sweep::SweepFile> partial = sweep_file_in(journal.yaml_path())) {
    const std::size_t rows = partial->results ? partial->results->rows : 0;
    if (!resume) {
      throw sweep::SweepError(fmt::format(
          "{}: holds an unfinished sweep ({}, {} rows done): add --resume to continue it (with "
          "the same command), or remove {} and {} to start again",
          out, journal.yaml_path(), rows, journal.yaml_path(), journal.csv_path()));
    }
    const std::string why =
        sweep::sweep_difference(partial->definition, partial->base, plan.definition(),
                                plan.base_scenario(), sweep::ShardMatch::kCountAndIndex);
    if (!why.empty()) {
      throw sweep::SweepError(
          fmt::format("--resume: {} is another sweep: {}", journal.yaml_path(), why));
    }
    if (!partial->results || partial->results->complete) {
      throw sweep::SweepError(fmt::format(
          "--resume: {}: expected results: complete: false with its rows and CRC-32", journal.yaml_path()));
    }
    const sweep::SweepPlan* run_plan = &plan;
    if (sweep::sweep_yaml(partial->definition, partial->base, {}) !=
        sweep::sweep_yaml(plan, {})) {  // the same sweep spelled otherwise: run the disk's
      start.disk_plan.emplace(partial->definition);
      run_plan = &*start.disk_plan;
    }
    const std::string csv =
        io::read_text_file(journal.csv_path(), sweep::kMaxResultsCsvBytes, "sweep journal");
    start.kept = sweep::checkpointed_rows(*run_plan, csv, *partial->results, journal.csv_path(),
                                          journal.yaml_path());
    return start;
  }
  if (!resume) return start;
  // No unfinished sweep: the complete one, if it is this sweep and intact, is left as it is.
  const fs::path yaml = fs::path(out) / "sweep.yaml";
  const std::optional<sweep::SweepFile> done = sweep_file_in(yaml);
  if (!done || !done->results || !done->results->complete ||
      done->results->rows != plan.runs().size() ||
      !sweep::sweep_difference(done->definition, done->base, plan.definition(),
                               plan.base_scenario(), sweep::ShardMatch::kCountAndIndex)
           .empty()) {
    return start;
  }
  const std::string csv_path = (fs::path(out) / "results.csv").string();
  const std::string csv = io::read_text_file(csv_path, sweep::kMaxResultsCsvBytes, "results file");
  if (sweep::crc32_of(csv) != done->results->crc32) {
    throw sweep::SweepError(fmt::format(
        "--resume: {} is this sweep, complete, but {} does not match the CRC-32 it records (it "
        "was changed or damaged); remove both to run the sweep again",
        yaml.string(), csv_path));
  }
  start.complete_already = true;
  return start;
}

}  // namespace

int run_sweep_command(const SweepOptions& o) {
  sweep::SweepDefinition d = definition(o);
  const unsigned threads =
      given(o.threads_option)
          ? static_cast<unsigned>(sweep::parse_count(o.threads, 1, 4096, "--threads " + o.threads))
          : sweep::default_threads();
  const sweep::SweepPlan command_plan(std::move(d));
  const std::string out = o.out.empty() ? "runs/sweep-" + command_plan.base_scenario().name : o.out;

  // Every run of the shard is loaded and checked as `run` would check it, before DIR is claimed
  // and the first run starts: a refused value fails the sweep now, with nothing written (and a
  // Ctrl-C meanwhile leaves nothing either). A resumed sweep is the same plan (inspect() checks).
  {
    const std::vector<std::size_t> shard = command_plan.runs();
    if (const std::optional<std::string> refused =
            sweep::refused_runs(command_plan, shard, threads)) {
      if (!o.allow_rejected) {
        throw sweep::SweepError(*refused + ": nothing was run (--allow-rejected makes them rows)");
      }
      std::cerr << "quadforce: note: " << *refused
                << ": they are rejected rows (--allow-rejected)\n";
    }
  }

  // DIR is claimed (checked, created, locked against every other writer: io::OutputDir) and the
  // journal opened before the directory is looked at or any run starts, so that a bad --out
  // fails at once and what is seen there is not changed meanwhile. An error before start()
  // removes what they created.
  io::OutputDir out_dir(out);
  sweep::Journal journal(out_dir);
  Start start = inspect(command_plan, journal, o.resume);
  const sweep::SweepPlan& plan = start.disk_plan ? *start.disk_plan : command_plan;
  const sweep::SweepDefinition& def = plan.definition();
  const std::size_t shard_runs = plan.runs().size();
  const std::string scope =
      def.shard ? fmt::format(", shard {}: {} of {} runs", def.shard->text(), shard_runs,
                              plan.run_count())
                : fmt::format(": {} runs", plan.run_count());
  if (start.complete_already) {
    fmt::print("sweep {}: complete already in {} ({} runs; results.csv matches its CRC-32 in "
               "sweep.yaml): nothing to run\n",
               plan.base_scenario().name, out, shard_runs);
    return 0;
  }

  sweep::SweepResults results;
  double wall = 0.0;
  int stop_signal = 0;
  {
    // Also while writing: a Ctrl-C then is too late to stop anything and is ignored.
    const StopSignals signals;
    const std::size_t kept = start.kept.rows;
    ProgressLine progress(kept);
    journal.start(plan, std::move(start.kept));
    sweep::ExecuteOptions options;
    options.threads = threads;
    options.skip = kept;
    options.stop = &g_stop;
    options.finished = [&](const sweep::RunOutcome& r) { journal.append(r); };
    options.progress = [&](std::size_t done, std::size_t total) {
      journal.flush();
      progress.update(done, total);
    };
    const auto start_time = Clock::now();
    results = sweep::execute(plan, options);
    wall = std::chrono::duration<double>(Clock::now() - start_time).count();
    progress.clear();
    journal.checkpoint();
    if (g_stop) stop_signal = g_signal != 0 ? static_cast<int>(g_signal) : SIGINT;
    if (!results.interrupted()) {
      // Complete: results.csv and sweep.yaml appear (replacing an earlier sweep's), then the
      // journal goes.
      const std::string yaml =
          sweep::sweep_yaml(plan, sweep::ResultsRecord{true, journal.rows(), journal.crc32()});
      out_dir.commit({{"results.csv", journal.text()}, {"sweep.yaml", yaml}});
      journal.remove();
    }
  }

  const std::array<std::size_t, sweep::kRunStatusCount> counts = status_counts(journal.text());
  // "3 ok, 1 unstable, 0 no_contact, 2 diverged, 0 drifted, 0 rejected"
  std::string tally;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    tally += fmt::format("{}{} {}", i == 0 ? "" : ", ", counts[i],
                         sweep::status_name(static_cast<sweep::RunStatus>(i)));
  }
  if (results.interrupted()) {
    std::cerr << fmt::format(
        "quadforce: interrupted: {} of {} runs done ({}); their rows are in {}; continue with "
        "the same command and --resume\n",
        results.done(), results.planned, tally, journal.csv_path());
    return 128 + stop_signal;
  }
  const std::size_t ran = results.outcomes.size();
  const std::string kept =
      results.skipped == 0 ? std::string()
                           : fmt::format(" ({} kept from {}, {} run now)", results.skipped,
                                         journal.csv_path(), ran);
  fmt::print(
      "sweep {}{}{} on {} thread{} in {:.2f} s ({:.1f} runs/s): {}\n",
      plan.base_scenario().name, scope, kept, threads, threads == 1 ? "" : "s", wall,
      wall > 0.0 ? static_cast<double>(ran) / wall : 0.0, tally);
  fmt::print("wrote {}/results.csv, sweep.yaml\n", out);
  return 0;
}

int run_sweep_merge_command(const SweepMergeOptions& o) {
  sweep::check_merge_output(o.out, o.dirs);
  std::vector<sweep::ShardOutput> shards;
  for (const std::string& dir : o.dirs) shards.push_back(sweep::read_shard_output(dir));
  const sweep::MergedSweep merged = sweep::merge_shards(shards);
  io::write_output_files(o.out,
                         {{"results.csv", merged.results_csv}, {"sweep.yaml", merged.sweep_yaml}});
  fmt::print("merged {} shards of the sweep of {}: {} runs\n", merged.shards, merged.name,
             merged.runs);
  fmt::print("wrote {}/results.csv, sweep.yaml\n", o.out);
  return 0;
}

}  // namespace quadforce::cli
