#include "quadforce/io/summary_json.hpp"

namespace quadforce::io {
namespace {

nlohmann::ordered_json optional_number(const std::optional<double>& value) {
  return value ? nlohmann::ordered_json(*value) : nlohmann::ordered_json(nullptr);
}

}  // namespace

nlohmann::ordered_json summary_json(const Scenario& scenario, const RunSummary& r,
                                    double wall_time_s) {
  nlohmann::ordered_json j;
  j["scenario"] = scenario.name;
  j["duration_s"] = scenario.time.duration_s;
  j["physics_dt_s"] = scenario.time.physics_dt_s;
  j["control_dt_s"] = scenario.time.control_dt_s;
  j["steps"] = r.physics_steps;
  const SurfaceParams& surface = scenario.plant.surface;
  j["surface_normal"] = {surface.normal_W.x(), surface.normal_W.y(), surface.normal_W.z()};
  j["surface_distance_m"] = surface.distance_m();
  j["surface_stiffness_N_per_m"] = surface.stiffness_N_per_m;
  j["contact_time_s"] = optional_number(r.contact_time_s);
  j["peak_force_N"] = r.peak_force_N;
  j["peak_force_time_s"] = r.peak_force_time_s;
  j["force_overshoot_N"] = r.force_overshoot_N;
  j["impact_peak_force_N"] = r.impact_peak_force_N;
  j["impact_peak_time_s"] = optional_number(r.impact_peak_time_s);
  j["force_settling_time_s"] = optional_number(r.force_settling_time_s);
  j["final_force_N"] = r.final_force_N;
  j["final_z_m"] = r.final_z_m;
  j["max_penetration_m"] = r.max_penetration_m;
  j["max_tilt_rad"] = r.max_tilt_rad;
  j["yaw_rmse_rad"] = r.yaw_rmse_rad;
  j["wall_time_s"] = wall_time_s;
  return j;
}

}  // namespace quadforce::io
