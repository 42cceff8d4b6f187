// How a run is drawn in 3D (run_scene.hpp).
#include "quadforce/io/run_scene.hpp"

#include <Eigen/Geometry>

#include <string>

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

std::vector<SceneSurface> scene_surfaces(const Scenario& s, const TrajectoryTable& tr) {
  const Vec3 start_W = row_pose(tr, 0).position_W_m;
  std::vector<SceneSurface> out;
  const auto add = [&](std::string name, const SurfaceParams& p, bool at_tool,
                       std::string_view force, std::string_view friction) {
    const std::optional<SurfaceDrawing> d = surface_drawing(p, start_W);
    const std::optional<std::size_t> f = tr.find(force);
    if (!d || !f) return;
    out.push_back({std::move(name), p, at_tool, *d, *f, tr.find(friction)});
  };
  add("surface", s.plant.surface, true, "f_contact", "f_t_x");
  for (std::size_t i = 0; i < s.plant.planes.size(); ++i) {
    const std::string plane = "plane" + std::to_string(i);
    add("planes[" + std::to_string(i) + "]", s.plant.planes[i], s.plant.planes[i].touches_tool,
        plane + "_f_contact", plane + "_f_t_x");
  }
  return out;
}

Vec3 surface_force_W_N(const SceneSurface& surface, const TrajectoryTable& tr, std::size_t r) {
  Vec3 f = surface.params.normal_W * tr.at(r, surface.force_column);
  if (const std::optional<std::size_t> c = surface.friction_column) {
    f += Vec3(tr.at(r, *c), tr.at(r, *c + 1), tr.at(r, *c + 2));
  }
  return f;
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
