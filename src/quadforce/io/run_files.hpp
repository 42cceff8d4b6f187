// A finished run read back from its directory (docs/outputs.md): scenario.yaml and the trajectory
// (trajectory.npy if present, else trajectory.csv), for the commands that turn a run into another
// form (`quadforce export`, `quadforce view`).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "quadforce/sim/scenario.hpp"

namespace quadforce::io {

/// A trajectory read back: rows x kTrajectoryColumnCount doubles, row-major, in the column
/// order of trajectory_columns.hpp.
struct TrajectoryTable {
  std::size_t rows = 0;
  std::vector<double> values;
  /// Column `name`'s index; throws std::invalid_argument for a name that is not a column.
  static std::size_t column(std::string_view name);
  double at(std::size_t row, std::size_t column) const;
  /// Throws std::invalid_argument "trajectory row N: ..." unless there is at least one row and
  /// the times t are >= 0 s and increasing.
  void check_times() const;
};

/// The table of `data`, rows of kTrajectoryColumnCount little-endian doubles (the data of a
/// trajectory.npy: TrajectoryNpy::data()); its size must be a whole number of rows.
TrajectoryTable trajectory_table(std::string_view data);

/// Reads `path`, a trajectory.npy this program wrote: its header must be exactly the one
/// trajectory_npy_header writes (the same fields in the same order) and its data a whole number
/// of rows. Throws FileReadError naming the file and what was expected.
TrajectoryTable read_trajectory_npy(const std::string& path);
/// Reads `path`, a trajectory.csv: its first line must be trajectory_csv_header() and every
/// other line as many numbers. Throws FileReadError "PATH:LINE: ..." on the first bad line.
TrajectoryTable read_trajectory_csv(const std::string& path);

/// The largest trajectory file read (bytes): 4 GiB, a 60 s run at 1 kHz is 15 MB of .npy.
inline constexpr std::uint64_t kMaxTrajectoryFileBytes = std::uint64_t{4} << 30;

/// A run directory's scenario and trajectory.
struct RunFiles {
  Scenario scenario;
  TrajectoryTable trajectory;
  std::string trajectory_path;  ///< the file the trajectory came from
};

/// Reads RUN_DIR's scenario.yaml and its trajectory (trajectory.npy if present, else
/// trajectory.csv), whose times must pass check_times. Throws FileReadError naming the file
/// when either is missing or bad.
RunFiles read_run_dir(const std::string& run_dir);

}  // namespace quadforce::io
