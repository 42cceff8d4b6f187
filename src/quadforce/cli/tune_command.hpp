// `quadforce tune`: optimise scenario values against an objective and constraints over the
// run's metrics, each evaluation over a robust set (docs/tuning.md).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace quadforce::cli {

struct TuneOptions {
  std::string source;  ///< a built-in name or a scenario file
  std::vector<std::string> params;
  std::string objective;
  std::vector<std::string> constraints;
  std::vector<std::string> robust;
  std::vector<std::string> sets;
  std::string samples = "1";
  std::string aggregate = "worst";
  std::string budget = "100";
  std::string seed = "0";
  std::string threads;  ///< empty: the CPUs this process may use
  std::string algorithm = "LN_COBYLA";
  std::string out;
};

CLI::App* add_tune_command(CLI::App& app, TuneOptions& options);

/// Runs the optimisation and writes DIR; returns the exit status. Throws on errors (nothing is
/// written then).
int run_tune_command(const TuneOptions& options);

}  // namespace quadforce::cli
