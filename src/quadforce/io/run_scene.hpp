// How a run is drawn in 3D, one definition for the MCAP log (run_mcap.hpp) and the viewer page
// (view/run_view.hpp). World frame z up, body x forward, y left, z up (docs/conventions.md).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "quadforce/io/run_files.hpp"
#include "quadforce/model/math.hpp"
#include "quadforce/model/surface.hpp"
#include "quadforce/model/vehicle.hpp"

namespace quadforce::io {

/// The length (m) of a rotor's thrust arrow per newton of thrust.
inline constexpr double kThrustArrow_m_per_N = 0.05;
/// The length (m) of the contact force arrow per newton.
inline constexpr double kForceArrow_m_per_N = 0.05;

/// The rotor centres in the body frame (m), in eq. (2)'s order F, B, R, L: Front +x, Back -x,
/// Right -y, Left +y, each an arm length from the centre of gravity.
std::array<Vec3, 4> rotor_positions_B_m(const VehicleParams& vehicle);

/// The surface drawn as a thin box: 4 m square around the foot, on the plane, of the point
/// `near_W_m` (the run's start position), 2 cm thick on its solid side (-normal).
struct SurfaceDrawing {
  Vec3 centre_W_m;
  Quat orientation_W;  ///< the box's z axis along the surface normal
  Vec3 size_m;
};
/// The drawing of `surface`, or none when there is no surface (stiffness 0).
std::optional<SurfaceDrawing> surface_drawing(const SurfaceParams& surface, const Vec3& near_W_m);

/// A surface of the run as it is drawn: environment.surface (the one whose force the task
/// regulates) and each plane of environment.planes, in that order, those of stiffness 0 left out.
struct SceneSurface {
  std::string name;     ///< "surface", "planes[0]", ...
  SurfaceParams params;
  bool at_tool;         ///< its force acts at the tool point, else at the centre of gravity
  SurfaceDrawing drawing;
  std::size_t force_column;                    ///< its normal force (f_contact, planeI_f_contact)
  std::optional<std::size_t> friction_column;  ///< the first of its f_t_x, f_t_y, f_t_z, if any
};
/// The surfaces of a run of `s` whose trajectory is `trajectory` (its columns; drawn around its
/// first position).
std::vector<SceneSurface> scene_surfaces(const Scenario& s, const TrajectoryTable& trajectory);

/// The force of `surface` on the vehicle at row `row` (N, world frame): its normal force along
/// its normal, plus its friction where the trajectory has it.
Vec3 surface_force_W_N(const SceneSurface& surface, const TrajectoryTable& trajectory,
                       std::size_t row);

/// The vehicle's pose at row `row` of a trajectory: position (m) and the attitude q_WB from its
/// roll, pitch and yaw (quaternion_from_euler, the model's Z-Y-X convention).
struct RowPose {
  Vec3 position_W_m;
  Quat q_WB;
};
RowPose row_pose(const TrajectoryTable& trajectory, std::size_t row);

}  // namespace quadforce::io
