#include "quadforce/io/trajectory_columns.hpp"

namespace quadforce::io {

std::string trajectory_column_names(std::string_view separator) {
  std::string names;
  for (const TrajectoryColumn& c : kTrajectoryColumns) {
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
