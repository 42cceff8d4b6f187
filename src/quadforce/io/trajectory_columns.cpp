#include "quadforce/io/trajectory_columns.hpp"

namespace quadforce::io {

namespace {

// One column at a time: GCC 12 sees an out-of-bounds copy in vector::insert of an array's range
// here (a false positive, -Warray-bounds).
template <std::size_t n>
void append(std::vector<TrajectoryColumn>& out, const std::array<TrajectoryColumn, n>& group) {
  for (const TrajectoryColumn& c : group) out.push_back(c);
}

}  // namespace

std::vector<TrajectoryColumn> TrajectoryLayout::extra_columns() const {
  std::vector<TrajectoryColumn> out;
  if (position_references) append(out, kPositionReferenceColumns);
  if (surface_friction) append(out, kSurfaceFrictionColumns);
  for (std::size_t i = 0; i < planes && i < kMaxPlanes; ++i) append(out, kPlaneColumns[i]);
  return out;
}

std::vector<TrajectoryColumn> TrajectoryLayout::columns() const {
  std::vector<TrajectoryColumn> out;
  append(out, kTrajectoryColumns);
  for (const TrajectoryColumn& c : extra_columns()) out.push_back(c);
  return out;
}

TrajectoryLayout trajectory_layout(const Scenario& s) {
  TrajectoryLayout layout;
  layout.position_references = s.gains.position.mode == HorizontalMode::kPosition ||
                               s.references.x_m.is_set() || s.references.y_m.is_set();
  layout.surface_friction = s.plant.surface.friction.mu_static > 0.0;
  layout.planes = s.plant.planes.size();
  return layout;
}

std::vector<TrajectoryLayout> trajectory_layouts() {
  std::vector<TrajectoryLayout> out;
  for (const bool references : {false, true}) {
    for (const bool friction : {false, true}) {
      for (std::size_t planes = 0; planes <= kMaxPlanes; ++planes) {
        out.push_back({references, friction, planes});
      }
    }
  }
  return out;
}

std::string trajectory_column_names(std::string_view separator, const TrajectoryLayout& layout) {
  std::string names;
  for (const TrajectoryColumn& c : layout.columns()) {
    if (!names.empty()) names += separator;
    names += c.name;
  }
  return names;
}

std::size_t trajectory_samples(const TickPlan& ticks) {
  if (ticks.physics_steps < 0 || ticks.output_every < 1) return 0;
  return static_cast<std::size_t>(ticks.physics_steps / ticks.output_every) + 1;
}

}  // namespace quadforce::io
