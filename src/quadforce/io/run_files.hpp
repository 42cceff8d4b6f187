// A finished run read back from its directory (docs/outputs.md): scenario.yaml and the trajectory
// (trajectory.npy if present, else trajectory.csv), for the commands that turn a run into another
// form (`quadforce export`, `quadforce view`).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "quadforce/io/files.hpp"
#include "quadforce/io/trajectory_columns.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce::io {

/// A trajectory read back: rows x layout.column_count() doubles, row-major, in the column
/// order of trajectory_columns.hpp (the core columns, then the layout's groups).
struct TrajectoryTable {
  std::size_t rows = 0;
  std::vector<double> values;
  TrajectoryLayout layout;
  /// Core column `name`'s index (the same in every layout); throws std::invalid_argument for a
  /// name that is not a core column.
  static std::size_t column(std::string_view name);
  /// The index of column `name` of this table's layout, or none.
  std::optional<std::size_t> find(std::string_view name) const;
  std::size_t columns() const { return stride_; }
  double at(std::size_t row, std::size_t column) const { return values[row * stride_ + column]; }
  /// Sets the layout (and with it the row length values are read with).
  void set_layout(const TrajectoryLayout& l);
  /// Throws std::invalid_argument "trajectory row N: ..." unless the table can be a trajectory
  /// of `s`: the columns of s's layout (trajectory_layout); at least one row; every value
  /// finite and of magnitude at most kMaxTrajectoryMagnitude; the times t >= 0 s, strictly
  /// increasing, and at most s's duration (plus half a physics step for the rounding of
  /// t = k dt).
  void check(const Scenario& s) const;

 private:
  std::size_t stride_ = kTrajectoryColumnCount;
};

/// The largest magnitude of a trajectory value read back (any unit): far beyond a state a run
/// can reach inside its envelope, and inside float32's range (the viewer's plots are float32,
/// and a double beyond it does not convert).
inline constexpr double kMaxTrajectoryMagnitude = 1e15;

/// The table of `data`, rows of `layout`'s columns as little-endian doubles (the data of a
/// trajectory.npy: TrajectoryNpy::data()); its size must be a whole number of rows.
TrajectoryTable trajectory_table(std::string_view data, const TrajectoryLayout& layout = {});

/// Reads `path`, a trajectory.npy this program wrote: its header must be exactly one that
/// trajectory_npy_header writes (the fields of one of trajectory_layouts(), in order) and its
/// data a whole number of rows of finite values. Throws FileReadError naming the file and what
/// was expected.
TrajectoryTable read_trajectory_npy(const std::string& path);
/// Reads `path`, a trajectory.csv: its first line must be the trajectory_csv_header() of one of
/// trajectory_layouts() and every other line as many finite numbers (nan, inf and their other
/// spellings are refused). Throws FileReadError "PATH:LINE: ..." on the first bad line.
TrajectoryTable read_trajectory_csv(const std::string& path);
/// The same from the file's bytes; `origin` names it in messages (the fuzzers' entry points).
TrajectoryTable parse_trajectory_npy(std::string_view bytes, const std::string& origin);
TrajectoryTable parse_trajectory_csv(std::string_view text, const std::string& origin);

/// The largest trajectory file read (bytes): 4 GiB, a 60 s run at 1 kHz is 15 MB of .npy.
inline constexpr std::uint64_t kMaxTrajectoryFileBytes = std::uint64_t{4} << 30;

/// The manifest of DIR, a finished output of ours, checked as docs/outputs.md tells a reader:
/// present (else DIR is being written, was interrupted, or is not ours), each listed file
/// present with the listed size, and every name of `required` listed. Read it again after the
/// files and compare its commit: a different one means a writer replaced them meanwhile.
/// Throws FileReadError naming DIR or the file.
OutputManifest read_checked_manifest(const std::string& dir,
                                     const std::vector<std::string>& required = {});

/// The trajectory file that `m`, the manifest of the run in DIR, lists: trajectory.npy if it
/// lists it, else trajectory.csv. Throws FileReadError "DIR: its manifest lists neither ..."
/// when it lists none (a run with --trajectory none).
const ManifestEntry& listed_trajectory(const OutputManifest& m, const std::string& dir);

/// A run directory's scenario and trajectory.
struct RunFiles {
  Scenario scenario;
  TrajectoryTable trajectory;
  std::string trajectory_path;  ///< the file the trajectory came from
};

/// Reads RUN_DIR as docs/outputs.md tells a reader to: its manifest must be present (else the
/// directory is being written, was interrupted, or is not a run's) and list scenario.yaml and
/// a trajectory (trajectory.npy if listed, else trajectory.csv), each read with the listed
/// size; the manifest is read again after the files, and a different commit means that a
/// writer replaced the run meanwhile. The trajectory must pass TrajectoryTable::check. Throws
/// FileReadError naming the directory or the file, and what was expected.
RunFiles read_run_dir(const std::string& run_dir);

}  // namespace quadforce::io
