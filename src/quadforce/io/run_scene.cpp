// How a run is drawn in 3D (run_scene.hpp).
#include "quadforce/io/run_scene.hpp"

#include <Eigen/Geometry>

namespace quadforce::io {

std::array<Vec3, 4> rotor_positions_B_m(const VehicleParams& vehicle) {
  const double l = vehicle.arm_length_m;
  return {Vec3(l, 0, 0), Vec3(-l, 0, 0), Vec3(0, -l, 0), Vec3(0, l, 0)};
}

std::optional<SurfaceDrawing> surface_drawing(const SurfaceParams& surface, const Vec3& near_W_m) {
  if (!(surface.stiffness_N_per_m > 0.0)) return std::nullopt;
  constexpr double kSide_m = 4.0;
  constexpr double kThickness_m = 0.02;
  const Vec3& n_W = surface.normal_W;
  const Vec3 foot = near_W_m - n_W * n_W.dot(near_W_m - surface.point_W_m);
  return SurfaceDrawing{foot - n_W * (kThickness_m / 2),
                        Quat(Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), n_W)),
                        Vec3(kSide_m, kSide_m, kThickness_m)};
}

RowPose row_pose(const TrajectoryTable& tr, std::size_t r) {
  static const std::size_t c_x = TrajectoryTable::column("x"), c_y = TrajectoryTable::column("y"),
                           c_z = TrajectoryTable::column("z");
  static const std::size_t c_roll = TrajectoryTable::column("roll"),
                           c_pitch = TrajectoryTable::column("pitch"),
                           c_yaw = TrajectoryTable::column("yaw");
  return {Vec3(tr.at(r, c_x), tr.at(r, c_y), tr.at(r, c_z)),
          quaternion_from_euler({tr.at(r, c_roll), tr.at(r, c_pitch), tr.at(r, c_yaw)})};
}

}  // namespace quadforce::io
