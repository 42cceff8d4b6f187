// `quadforce sweep` (many runs of one scenario over swept values, on a pool of threads, into
// results.csv) and `quadforce sweep-merge` (the shards of a sweep put back together).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace quadforce::cli {

struct SweepOptions {
  std::string source;  ///< a built-in name, a scenario file or a sweep.yaml
  std::vector<std::string> params;
  std::vector<std::string> sets;
  std::string samples;
  std::string seed;
  std::string threads;
  std::string shard;
  std::string out;
  /// Continue the unfinished sweep in `out` from its journal (see docs/sweeps.md).
  bool resume = false;
  /// Runs whose values `run` would refuse become `rejected` rows instead of stopping the sweep
  /// before its first run (the check is made all the same, and its finding printed).
  bool allow_rejected = false;
  /// Set by add_sweep_command: which of the options above were given.
  const CLI::Option* samples_option = nullptr;
  const CLI::Option* seed_option = nullptr;
  const CLI::Option* threads_option = nullptr;
  const CLI::Option* shard_option = nullptr;
};

struct SweepMergeOptions {
  std::vector<std::string> dirs;
  std::string out;
};

CLI::App* add_sweep_command(CLI::App& app, SweepOptions& options);
CLI::App* add_sweep_merge_command(CLI::App& app, SweepMergeOptions& options);

/// Runs the sweep; returns the exit status (0, or 128 + the signal when interrupted by SIGINT
/// or SIGTERM: the finished rows are then in the journal, DIR/results.partial.csv). Throws on
/// errors (nothing is written then, but for the journal of a sweep that had started).
int run_sweep_command(const SweepOptions& options);
int run_sweep_merge_command(const SweepMergeOptions& options);

}  // namespace quadforce::cli
