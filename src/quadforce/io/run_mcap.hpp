// A finished run as an MCAP log that Foxglove opens (`quadforce export RUN_DIR --format mcap`):
// the run directory's trajectory (trajectory.npy, else trajectory.csv) and scenario.yaml become
// JSON messages with Foxglove's well-known schemas (docs/outputs.md, "MCAP log"):
//   /tf       foxglove.FrameTransform  world -> base_link: position (m) and attitude, each sample
//   /vehicle  foxglove.SceneUpdate     the vehicle in base_link: arms and rotors, and an arrow
//                                      per rotor along +z_B of length thrust * 0.05 m/N
//                                      (the drawing of run_scene.hpp)
//   /scene    foxglove.SceneUpdate     in world: each surface (environment.surface, id
//                                      "surface", and each plane, "planes[I]": a thin cube) and
//                                      its force on the vehicle, friction included, as an arrow
//                                      ending where it acts (the tool point, or the centre of
//                                      gravity for a plane touched there): "contact_force",
//                                      "contact_force_planes[I]"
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

#include "quadforce/io/run_files.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce::io {

/// /vehicle and /scene are sampled at most this often (s of run time): 50 Hz, a display rate.
inline constexpr double kSceneInterval_s = 0.02;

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

/// An upper bound of the memory (bytes) that run_to_mcap takes for `samples` samples over
/// `duration_s`: the file and the messages being built. Measured peak growth of the process
/// (paper-force, /usr/bin/time's maximum resident size): about 1190 B per sample plus 3810 B per
/// sample that carries the 50 Hz scene; the bound is 1.5 times that, plus 1 MiB.
std::uint64_t mcap_memory_bytes(std::uint64_t samples, double duration_s);

/// The MCAP of the run in RUN_DIR (read_run_dir). Throws (naming the file) when its scenario or
/// trajectory is missing or bad.
RunMcap run_dir_to_mcap(const std::string& run_dir, std::string_view library);

}  // namespace quadforce::io
