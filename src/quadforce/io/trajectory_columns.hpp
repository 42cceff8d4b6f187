// The trajectory's columns: their names, their order and how each value is taken from a Sample.
// The one table behind trajectory.csv (its header and fields) and trajectory.npy (its field
// names and values); docs/outputs.md documents every column. The first 24 are the stable core.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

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

inline constexpr std::size_t kTrajectoryColumnCount = kTrajectoryColumns.size();

/// One sample's values, in column order.
using TrajectoryRow = std::array<double, kTrajectoryColumnCount>;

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

/// The column names joined by `separator`, e.g. the CSV header with ",".
std::string trajectory_column_names(std::string_view separator);

/// Samples in a run of this plan: one at every output_every-th tick from tick 0 to the last.
std::size_t trajectory_samples(const TickPlan& ticks);

}  // namespace quadforce::io
