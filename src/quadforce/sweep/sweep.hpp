// Parameter sweeps: many runs of one base scenario, each with its own values of the swept keys,
// on a pool of threads, summarised one row per run in results.csv. See docs/sweeps.md.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "quadforce/sim/scenario.hpp"
#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/sweep/param_spec.hpp"

namespace YAML {
class Node;
}  // namespace YAML

namespace quadforce::sweep {

/// The most runs one sweep may have (all shards together).
inline constexpr std::uint64_t kMaxRuns = 10'000'000;
/// The largest results.csv (or journal) read back, by --resume and sweep-merge: kMaxRuns rows
/// of up to about 1.6 kB (the metrics and a bounded message).
inline constexpr std::uint64_t kMaxResultsCsvBytes = std::uint64_t{16} << 30;

/// Where every run's scenario comes from: the scenario text as read (a file or a built-in) and
/// the --set overrides given for all runs.
struct BaseScenario {
  std::string origin;        ///< as in messages: a path, or "scenarios/NAME.yaml (built-in)"
  std::string default_name;  ///< the name when the text has no `name:` key
  std::string text;
  std::vector<std::string> overrides;  ///< "key=value", applied before a run's own values

  static BaseScenario from(const io::ScenarioSource& source, std::vector<std::string> overrides);
  io::ScenarioSource source() const { return {origin, text, default_name}; }
  bool operator==(const BaseScenario&) const = default;
};

/// Everything that defines a sweep (the content of sweep.yaml).
struct SweepDefinition {
  BaseScenario base;
  std::vector<Param> params;  ///< in --param order: list and range params form the grid
  std::uint64_t samples = 1;  ///< draws per grid point; only with a random param
  std::uint64_t seed = 0;     ///< of the one std::mt19937_64 that draws every random value
  std::optional<Shard> shard;

  bool has_random() const;
};

/// A checked sweep with every run's values fixed: run r is grid point r / samples (the first
/// grid param varies slowest) and draw r % samples of it. Random values are drawn here, in run
/// order, for the whole sweep (not only this shard's runs).
class SweepPlan {
 public:
  /// Throws SweepError (bad params, samples, size, unknown keys) or io::ScenarioError (the
  /// base scenario, with its overrides, does not load).
  explicit SweepPlan(SweepDefinition definition);

  const SweepDefinition& definition() const { return def_; }
  const Scenario& base_scenario() const { return base_; }
  std::size_t grid_size() const { return grid_size_; }
  /// Runs of the whole sweep, every shard included.
  std::size_t run_count() const { return run_count_; }
  /// This shard's runs (all runs without a shard), ascending.
  std::vector<std::size_t> runs() const;
  /// The values of run `run`, one text per param, as given to the scenario loader.
  std::vector<std::string> values(std::size_t run) const;
  /// The base overrides, then "key=value" for every param.
  std::vector<std::string> overrides(std::size_t run) const;
  /// The scenario of run `run`, as io::load_scenario(base text, overrides(run)) gives it
  /// (throws io::ScenarioError if a value is rejected).
  Scenario scenario(std::size_t run) const;

 private:
  /// `resolved`: the base scenario as YAML, every key written out (parsed once, in the
  /// constructor).
  void check_key(const Param& param, const YAML::Node& resolved) const;
  /// "key=value" for every param of run `run`.
  std::vector<std::string> param_overrides(std::size_t run) const;

  SweepDefinition def_;
  /// The base text parsed once, its overrides applied (set in the constructor, after the
  /// checks of the params).
  std::optional<io::ScenarioVariants> variants_;
  Scenario base_;
  std::vector<std::size_t> grid_;    ///< indices of the list and range params
  std::vector<std::size_t> random_;  ///< indices of the random params
  std::size_t grid_size_ = 1;
  std::size_t run_count_ = 1;
  std::vector<double> draws_;  ///< draws_[run * random_.size() + j]
};

/// A run's status in results.csv: the episode's (EpisodeStatus), or kRejected when its values
/// do not make a scenario (it never ran).
enum class RunStatus { kOk, kUnstable, kNoContact, kDiverged, kDrifted, kRejected };
inline constexpr std::size_t kRunStatusCount = 6;
const char* status_name(RunStatus status);
RunStatus run_status(EpisodeStatus status);

struct RunOutcome {
  std::size_t run = 0;
  RunStatus status = RunStatus::kOk;
  RunSummary summary;   ///< all but kRejected (a diverged run's: up to the divergence)
  std::string message;  ///< why, for kDiverged (the divergence) and kRejected
};

/// Loads and runs one run (no trajectory). A rejected value or a divergence is an outcome.
RunOutcome run_one(const SweepPlan& plan, std::size_t run);

/// Loads and runs up to kLaneCount runs, those that can share SIMD lanes (a kind with a compiled
/// law, ControllerRegistry::share_lanes) as one CompiledLaw::simulate_lanes and the others
/// alone: the outcomes are those of run_one, in order.
std::vector<RunOutcome> run_several(const SweepPlan& plan, std::span<const std::size_t> runs);

struct ExecuteOptions {
  unsigned threads = 1;
  /// The first `skip` runs of the shard are done already (a resumed sweep): they are not run.
  std::size_t skip = 0;
  /// Once true, no further run starts; the runs in progress finish.
  const std::atomic<bool>* stop = nullptr;
  /// Called on the calling thread for every finished run, in run order, as soon as the runs
  /// before it are finished too (at each progress report and at the end, before `progress`).
  std::function<void(const RunOutcome&)> finished;
  /// Called on the calling thread about every progress_period, and once at the end. `done`
  /// counts the skipped runs.
  std::function<void(std::size_t done, std::size_t total)> progress;
  std::chrono::milliseconds progress_period{100};
};

struct SweepResults {
  std::vector<RunOutcome> outcomes;  ///< the runs finished here, in run order, after the skipped
  std::size_t skipped = 0;           ///< ExecuteOptions::skip
  std::size_t planned = 0;           ///< this shard's runs, the skipped ones included
  std::size_t done() const { return skipped + outcomes.size(); }
  bool interrupted() const { return done() < planned; }
};

/// Runs this shard's runs (after the skipped ones) on `threads` workers, each taking the next
/// runs from a shared counter. The outcomes do not depend on the number of threads. When
/// stopped, the finished runs are the next ones of the shard, in order.
SweepResults execute(const SweepPlan& plan, const ExecuteOptions& options);

/// The scenario of each of `runs` loaded, on `threads` workers, before any of them runs: every
/// check that `quadforce run` makes (the loader's, the time plan's and the controller's:
/// kinds/scenario_check.hpp). When one is refused: the loader's message for the first such run
/// (lowest index) as it is, then "(run R: KEY=VALUE, ...; N of the M runs checked are
/// refused)"; nullopt when none is.
std::optional<std::string> refused_runs(const SweepPlan& plan, std::span<const std::size_t> runs,
                                        unsigned threads);

/// summary.json's metrics in results.csv, in order: the names of metric_fields()
/// (sim/metrics.hpp); status and message follow them.
const std::vector<std::string>& metric_names();
std::string results_csv_header(const SweepDefinition& definition);
/// One row of results.csv, its newline included.
std::string results_row(const SweepPlan& plan, const RunOutcome& outcome);
/// results.csv: the header, then one row per outcome.
std::string results_csv(const SweepPlan& plan, const std::vector<RunOutcome>& outcomes);
/// The records of a CSV text, each with its line ending (quoted fields may hold newlines); a
/// last record without one (a line cut short) is included as it is.
std::vector<std::string_view> csv_records(std::string_view text);
/// The run index in the first field of a results.csv row, if it is one.
std::optional<std::size_t> run_of_record(std::string_view record);
/// The status of a results.csv row (its second-last field), if it is one.
std::optional<RunStatus> status_of_record(std::string_view record);
/// A CSV field per RFC 4180: quoted (inner quotes doubled) if it holds , " CR or LF, or if
/// `always` and it is not empty.
std::string csv_field(std::string_view text, bool always = false);

/// The CPUs this process may run on (its affinity mask: what taskset, cgroups or SLURM allow),
/// else std::thread::hardware_concurrency(); at least 1.
unsigned default_threads();

}  // namespace quadforce::sweep
