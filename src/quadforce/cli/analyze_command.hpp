// `quadforce analyze`: the linearised altitude/force loop in contact (kinds/contact_analysis.hpp),
// its poles, force time constant, damping and stability, as text or JSON.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace quadforce::cli {

struct AnalyzeOptions {
  std::string scenario;
  std::vector<std::string> sets;
  bool json = false;
};

/// Adds the `analyze` subcommand to `app`; its arguments land in `options`.
CLI::App* add_analyze_command(CLI::App& app, AnalyzeOptions& options);

/// Loads the scenario, analyses it and prints the result; returns 0. Throws on errors (a
/// scenario that does not load, a loop the model does not cover).
int run_analyze_command(const AnalyzeOptions& options);

}  // namespace quadforce::cli
