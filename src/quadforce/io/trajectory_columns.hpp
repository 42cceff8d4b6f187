// The trajectory's columns: their names, their order and how each value is taken from a Sample.
// The one table behind trajectory.csv (its header and fields) and trajectory.npy (its field
// names and values); docs/outputs.md documents every column. The 32 core columns come first in
// every run; groups of further columns follow when the scenario has what they describe
// (TrajectoryLayout), so that the paper's runs keep their files byte for byte.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "quadforce/sim/scenario.hpp"
#include "quadforce/engine/simulator.hpp"

namespace quadforce::io {

struct TrajectoryColumn {
  std::string_view name;
  double (*value)(const Sample&);  ///< the value of this column in a sample
};

// clang-format off
inline constexpr std::array<TrajectoryColumn, 32> kTrajectoryColumns{{
    {"t",           [](const Sample& s) { return s.t_s; }},
    {"x",           [](const Sample& s) { return s.state.p_W_m.x(); }},
    {"y",           [](const Sample& s) { return s.state.p_W_m.y(); }},
    {"z",           [](const Sample& s) { return s.state.p_W_m.z(); }},
    {"vx",          [](const Sample& s) { return s.state.v_W_m_s.x(); }},
    {"vy",          [](const Sample& s) { return s.state.v_W_m_s.y(); }},
    {"vz",          [](const Sample& s) { return s.state.v_W_m_s.z(); }},
    {"roll",        [](const Sample& s) { return s.euler.roll_rad; }},
    {"pitch",       [](const Sample& s) { return s.euler.pitch_rad; }},
    {"yaw",         [](const Sample& s) { return s.euler.yaw_rad; }},
    {"p",           [](const Sample& s) { return s.state.w_B_rad_s.x(); }},
    {"q",           [](const Sample& s) { return s.state.w_B_rad_s.y(); }},
    {"r",           [](const Sample& s) { return s.state.w_B_rad_s.z(); }},
    {"F_F",         [](const Sample& s) { return s.state.rotor_thrust_N[kFront]; }},
    {"F_B",         [](const Sample& s) { return s.state.rotor_thrust_N[kBack]; }},
    {"F_R",         [](const Sample& s) { return s.state.rotor_thrust_N[kRight]; }},
    {"F_L",         [](const Sample& s) { return s.state.rotor_thrust_N[kLeft]; }},
    {"f_contact",   [](const Sample& s) { return s.contact.normal_force_N; }},
    {"f_measured",  [](const Sample& s) { return s.f_measured_N; }},
    {"f_desired",   [](const Sample& s) { return s.references.force_N; }},
    {"z_ref",       [](const Sample& s) { return s.references.z_m; }},
    {"z_c",         [](const Sample& s) { return s.control.z_c_m; }},
    {"z_cmd",       [](const Sample& s) { return s.control.z_cmd_m; }},
    {"yaw_ref",     [](const Sample& s) { return s.references.yaw_rad; }},
    {"roll_ref",    [](const Sample& s) { return s.references.roll_rad; }},
    {"pitch_ref",   [](const Sample& s) { return s.references.pitch_rad; }},
    {"penetration", [](const Sample& s) { return s.contact.penetration_m; }},
    {"u_T",         [](const Sample& s) { return s.control.U[0]; }},
    {"u_phi",       [](const Sample& s) { return s.control.U[1]; }},
    {"u_theta",     [](const Sample& s) { return s.control.U[2]; }},
    {"u_psi",       [](const Sample& s) { return s.control.U[3]; }},
    {"force_control_engaged",
                    [](const Sample& s) { return s.control.force_control_engaged ? 1.0 : 0.0; }},
}};
// clang-format on

/// The core columns: the first of every trajectory, whatever its layout.
inline constexpr std::size_t kTrajectoryColumnCount = kTrajectoryColumns.size();

/// One sample's values of the core columns, in column order.
using TrajectoryRow = std::array<double, kTrajectoryColumnCount>;

namespace detail {
template <std::size_t i>
double plane_force(const Sample& s) { return s.contact.planes_normal_force_N[i]; }
template <std::size_t i>
double plane_penetration(const Sample& s) { return s.contact.planes_penetration_m[i]; }
template <std::size_t i, int k>
double plane_friction(const Sample& s) { return s.contact.planes_force_tangential_W_N[i][k]; }
}  // namespace detail

// The groups after the core columns, in this order (TrajectoryLayout says which a run has).
// clang-format off
/// The horizontal position references (m, world frame).
inline constexpr std::array<TrajectoryColumn, 2> kPositionReferenceColumns{{
    {"x_ref", [](const Sample& s) { return s.references.x_m; }},
    {"y_ref", [](const Sample& s) { return s.references.y_m; }},
}};
/// The surface's friction on the vehicle (N, world frame): the tangential part of its force,
/// whose normal part is f_contact along the surface's normal.
inline constexpr std::array<TrajectoryColumn, 3> kSurfaceFrictionColumns{{
    {"f_t_x", [](const Sample& s) { return s.contact.force_tangential_W_N.x(); }},
    {"f_t_y", [](const Sample& s) { return s.contact.force_tangential_W_N.y(); }},
    {"f_t_z", [](const Sample& s) { return s.contact.force_tangential_W_N.z(); }},
}};
/// Each further plane's normal force (N, >= 0), the penetration of the point it touches (m,
/// negative when apart) and its friction on the vehicle (N, world frame): its force is
/// planeI_f_contact along its normal plus the friction.
inline constexpr std::array<std::array<TrajectoryColumn, 5>, kMaxPlanes> kPlaneColumns{{
    {{{"plane0_f_contact",   detail::plane_force<0>},
      {"plane0_penetration", detail::plane_penetration<0>},
      {"plane0_f_t_x",       detail::plane_friction<0, 0>},
      {"plane0_f_t_y",       detail::plane_friction<0, 1>},
      {"plane0_f_t_z",       detail::plane_friction<0, 2>}}},
    {{{"plane1_f_contact",   detail::plane_force<1>},
      {"plane1_penetration", detail::plane_penetration<1>},
      {"plane1_f_t_x",       detail::plane_friction<1, 0>},
      {"plane1_f_t_y",       detail::plane_friction<1, 1>},
      {"plane1_f_t_z",       detail::plane_friction<1, 2>}}},
    {{{"plane2_f_contact",   detail::plane_force<2>},
      {"plane2_penetration", detail::plane_penetration<2>},
      {"plane2_f_t_x",       detail::plane_friction<2, 0>},
      {"plane2_f_t_y",       detail::plane_friction<2, 1>},
      {"plane2_f_t_z",       detail::plane_friction<2, 2>}}},
}};
// clang-format on
static_assert(kMaxPlanes == 3, "a group of plane columns per plane above");

/// Which groups follow the core columns (trajectory_layout gives a run's). The default is the
/// core alone.
struct TrajectoryLayout {
  bool position_references = false;  ///< kPositionReferenceColumns
  bool surface_friction = false;     ///< kSurfaceFrictionColumns
  std::size_t planes = 0;            ///< kPlaneColumns[0 .. planes)

  bool operator==(const TrajectoryLayout&) const = default;
  /// The columns after the core ones, in order.
  std::vector<TrajectoryColumn> extra_columns() const;
  /// Every column: the core's, then extra_columns().
  std::vector<TrajectoryColumn> columns() const;
  std::size_t column_count() const { return kTrajectoryColumnCount + extra_columns().size(); }
  /// A row of trajectory.npy: column_count() doubles.
  std::size_t row_bytes() const { return column_count() * sizeof(double); }
};

/// The layout of a run of `s`: x_ref and y_ref with the position loop (controller.horizontal
/// position) or when the scenario sets references.x or .y; the surface's friction when it has
/// friction (environment.surface.friction); a group per plane of environment.planes.
TrajectoryLayout trajectory_layout(const Scenario& s);

/// Every layout there is, the core alone first: a reader finds a file's among them.
std::vector<TrajectoryLayout> trajectory_layouts();

namespace detail {
template <std::size_t... I>
inline void fill_trajectory_row(const Sample& s, TrajectoryRow& row, std::index_sequence<I...>) {
  // Expanded at compile time: each accessor is a known function, inlined.
  ((row[I] = kTrajectoryColumns[I].value(s)), ...);
}
}  // namespace detail

inline TrajectoryRow trajectory_row(const Sample& s) {
  TrajectoryRow row;
  detail::fill_trajectory_row(s, row, std::make_index_sequence<kTrajectoryColumnCount>{});
  return row;
}

/// The column names of `layout` joined by `separator`, e.g. the CSV header with ",".
std::string trajectory_column_names(std::string_view separator,
                                    const TrajectoryLayout& layout = {});

/// Samples in a run of this plan: one at every output_every-th tick from tick 0 to the last.
std::size_t trajectory_samples(const TickPlan& ticks);

}  // namespace quadforce::io
