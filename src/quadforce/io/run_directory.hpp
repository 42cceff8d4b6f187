// A run directory's files (docs/outputs.md) and their commit: what `quadforce run` and a
// recorded Python episode (python/bindings/stepping_bindings.cpp) write, so that `plot`, `view`
// and `export` read either.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "quadforce/io/files.hpp"
#include "quadforce/sim/metrics.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce::io {

/// The names of a run directory's files.
inline constexpr const char* kTrajectoryCsvFile = "trajectory.csv";
inline constexpr const char* kTrajectoryNpyFile = "trajectory.npy";
inline constexpr const char* kSummaryFile = "summary.json";
inline constexpr const char* kScenarioFile = "scenario.yaml";
inline constexpr const char* kMcapFile = "run.mcap";
inline constexpr const char* kViewFile = "view.html";

/// Commits the run of `s` into `out` (claimed before the run): `trajectory` (a trajectory.csv
/// or trajectory.npy; none with --trajectory none), summary.json of (s, r, wall_time_s; NaN:
/// null), scenario.yaml (s resolved), then `logs` (run.mcap, view.html). `superseded`: the
/// files of an earlier run in `out` that this one does not write, removed so that the
/// directory never mixes two runs. Returns the names committed, in that order.
std::vector<std::string> commit_run(OutputDir& out, const Scenario& s, const RunSummary& r,
                                    double wall_time_s,
                                    const std::optional<OutputFileView>& trajectory,
                                    const std::vector<OutputFileView>& logs,
                                    const std::vector<std::string>& superseded);

}  // namespace quadforce::io
