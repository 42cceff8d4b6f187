// A finished run as an MCAP log that Foxglove opens (`quadforce export RUN_DIR --format mcap`):
// the run directory's trajectory (trajectory.npy, else trajectory.csv) and scenario.yaml become
// JSON messages with Foxglove's well-known schemas (docs/outputs.md, "MCAP log"):
//   /tf       foxglove.FrameTransform  world -> base_link: position (m) and attitude, each sample
//   /vehicle  foxglove.SceneUpdate     the vehicle in base_link: arms and rotors, and an arrow
//                                      per rotor along +z_B of length thrust * 0.05 m/N
//   /scene    foxglove.SceneUpdate     in world: the surface (a thin cube) and the contact
//                                      force on the vehicle as an arrow at the tool point
//   /signals  quadforce.Signals        t (s), z, z_ref (m), f_contact, f_desired (N), yaw,
//                                      yaw_ref (rad), F_F, F_B, F_R, F_L (N), each sample
// /vehicle and /scene are written at most every kSceneInterval of run time (a display rate),
// /tf and /signals at every trajectory sample. Log time = run time t (ns from the run's start).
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
};

/// Reads `path`, a trajectory.npy this program wrote: its header must be exactly the one
/// trajectory_npy_header writes (the same fields in the same order) and its data a whole number
/// of rows. Throws FileReadError naming the file and what was expected.
TrajectoryTable read_trajectory_npy(const std::string& path);
/// Reads `path`, a trajectory.csv: its first line must be trajectory_csv_header() and every
/// other line as many numbers. Throws FileReadError "PATH:LINE: ..." on the first bad line.
TrajectoryTable read_trajectory_csv(const std::string& path);

/// The largest trajectory file read (bytes): 4 GiB, a 60 s run at 1 kHz is 15 MB of .npy.
inline constexpr std::uint64_t kMaxTrajectoryFileBytes = std::uint64_t{4} << 30;

/// /vehicle and /scene are sampled at most this often (s of run time): 50 Hz, a display rate.
inline constexpr double kSceneInterval_s = 0.02;

/// The length (m) of a rotor's thrust arrow per newton of thrust.
inline constexpr double kThrustArrow_m_per_N = 0.05;
/// The length (m) of the contact force arrow per newton.
inline constexpr double kForceArrow_m_per_N = 0.05;

/// What a run's MCAP holds, for the report and tests.
struct RunMcap {
  std::string bytes;
  std::uint64_t tf_messages = 0, vehicle_messages = 0, scene_messages = 0, signal_messages = 0;
};

/// The MCAP of a run of `scenario` whose samples are `trajectory`. `library` names the writer in
/// the Header record. Throws std::invalid_argument if the trajectory has no rows or its times
/// are negative or not increasing.
RunMcap run_to_mcap(const Scenario& scenario, const TrajectoryTable& trajectory,
                    std::string_view library);

/// Reads RUN_DIR's scenario.yaml and its trajectory (trajectory.npy if present, else
/// trajectory.csv) and returns its MCAP. Throws (naming the file) when either is missing or bad.
RunMcap run_dir_to_mcap(const std::string& run_dir, std::string_view library);

}  // namespace quadforce::io
