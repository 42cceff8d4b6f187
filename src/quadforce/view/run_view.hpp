// `quadforce view RUN_DIR`: a run as one self-contained HTML page (docs/viewer.md): a 3D replay
// of the vehicle (its rotors with their thrust, the tool point, every surface and each one's
// force on the vehicle, friction included, the trace) beside the force and altitude plots, with play, pause, speed and a time slider.
// The page holds its script and style (viewer/src with three.js and uPlot, bundled at build
// time: viewer_bundle.hpp) and the run; it opens from disk in a browser and fetches nothing.
//
// The run is the JSON of <script id="quadforce-run" type="application/json">:
//   format                  "quadforce-view/2"
//   generator, scenario     the writing program, the scenario's name
//   about                   one line: duration, samples, replay rate
//   duration_s              the last sample's time t (s)
//   vehicle                 arm_length_m; rotor_positions_B_m (F, B, R, L; body frame, m);
//                           tool_offset_B_m (body frame, m)
//   surfaces                the surfaces (io::scene_surfaces: environment.surface first, then
//                           each plane), each with name, normal_W, point_W_m, stiffness_N_per_m,
//                           at_tool (its force acts at the tool point, else at the centre of
//                           gravity) and its drawing (run_scene.hpp): centre_W_m,
//                           quaternion_W_xyzw, size_m
//   thrust_arrow_m_per_N, force_arrow_m_per_N   the arrows' lengths per newton
//   replay                  rows, rate_hz, encoding "float64-le-base64" and channels: t, x, y, z,
//                           qx, qy, qz, qw (q_WB), roll, pitch, yaw, z_ref, f_contact, f_desired,
//                           F_F, F_B, F_R, F_L, and fK_x, fK_y, fK_z the force of surface K on
//                           the vehicle (N, world frame; io::surface_force_W_N); the
//                           trajectory's samples at most rate_hz apart
//                           (the first and the last always), each value the trajectory's double
//   plots                   rows, encoding "float32-le-base64" and channels t, z, z_ref,
//                           f_contact, f_desired: every sample (every k-th beyond kMaxPlotRows)
// Units SI, world frame z up (docs/conventions.md). The same run gives the same bytes.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "quadforce/io/run_files.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce::view {

struct ViewOptions {
  /// The replay's sample rate (Hz): the 3D scene steps through samples at least 1 / rate_hz
  /// apart. The plots keep every sample.
  double replay_rate_hz = 250.0;
};

/// The most samples a plot holds: longer runs are plotted every k-th sample.
inline constexpr std::size_t kMaxPlotRows = 200'000;

struct RunView {
  std::string html;
  std::size_t replay_rows = 0;
  std::size_t plot_rows = 0;
};

/// The page of a run of `scenario` whose samples are `trajectory`; `generator` names the writing
/// program. Throws std::invalid_argument for a trajectory without samples or with times that do
/// not increase, or a replay rate that is not a positive finite number.
RunView run_to_view(const Scenario& scenario, const io::TrajectoryTable& trajectory,
                    const ViewOptions& options, std::string_view generator);

/// An upper bound of the memory (bytes) that run_to_view takes for `samples` samples over
/// `duration_s` at `options`' replay rate: the JSON being built, its text and the page. Measured
/// peak growth of the process (paper-force at 1 kHz and 50 Hz output): about 220 B per plot
/// sample and 1550 B per replay sample beyond 2 MB for the script; the bound is 1.5 times that.
std::uint64_t view_memory_bytes(std::uint64_t samples, double duration_s,
                                const ViewOptions& options);

/// The page of the run in RUN_DIR (io::read_run_dir). Throws (naming the file) when its scenario
/// or trajectory is missing or bad.
RunView run_dir_to_view(const std::string& run_dir, const ViewOptions& options,
                        std::string_view generator);

}  // namespace quadforce::view
