// Small sweeps for the tests: the built-in paper-force cut to a fraction of a second.
#pragma once

#include <string>
#include <vector>

#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/sweep/merge.hpp"
#include "quadforce/sweep/sweep.hpp"
#include "quadforce/sweep/sweep_file.hpp"

namespace quadforce::sweep_test {

inline sweep::SweepDefinition short_sweep(const std::vector<std::string>& params,
                                          std::vector<std::string> sets = {"duration=0.2"}) {
  sweep::SweepDefinition d;
  d.base = sweep::BaseScenario::from(*io::builtin_source("paper-force"), std::move(sets));
  for (const std::string& p : params) d.params.push_back(sweep::parse_param(p));
  return d;
}

/// The whole results.csv of a sweep run on `threads` threads.
inline std::string results_of(const sweep::SweepPlan& plan, unsigned threads) {
  sweep::ExecuteOptions options;
  options.threads = threads;
  return sweep::results_csv(plan, sweep::execute(plan, options).outcomes);
}

/// The sweep.yaml that records `csv` as the complete results of `plan`.
inline std::string yaml_of(const sweep::SweepPlan& plan, const std::string& csv) {
  return sweep::sweep_yaml(
      plan, {true, sweep::csv_records(csv).size() - 1, sweep::crc32_of(csv)});
}

/// The output directory `dir` of a complete sweep, as sweep-merge reads it.
inline sweep::ShardOutput output_of(const std::string& dir, const sweep::SweepPlan& plan,
                                    unsigned threads) {
  const std::string csv = results_of(plan, threads);
  return {dir, yaml_of(plan, csv), csv};
}

/// The lines of a text (without their newlines).
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

}  // namespace quadforce::sweep_test
