#include "quadforce/io/summary_json.hpp"

namespace quadforce::io {

nlohmann::ordered_json summary_json(const Scenario& scenario, const RunSummary& r,
                                    double wall_time_s) {
  nlohmann::ordered_json j;
  j["scenario"] = scenario.name;
  j["duration_s"] = scenario.time.duration_s;
  j["physics_dt_s"] = scenario.time.physics_dt_s;
  j["control_dt_s"] = scenario.time.control_dt_s;
  const SurfaceParams& surface = scenario.plant.surface;
  j["surface_normal"] = {surface.normal_W.x(), surface.normal_W.y(), surface.normal_W.z()};
  j["surface_distance_m"] = surface.distance_m();
  j["surface_stiffness_N_per_m"] = surface.stiffness_N_per_m;
  j["status"] = status_name(r.status);
  for (const MetricField& m : metric_fields()) {
    const std::optional<double> v = m.value(r);
    if (!v) {
      j[m.name] = nullptr;
    } else if (m.is_count) {
      j[m.name] = static_cast<long long>(*v);
    } else {
      j[m.name] = *v;
    }
  }
  j["diverged_cause"] = r.status == EpisodeStatus::kDiverged
                            ? nlohmann::ordered_json(r.diverged_cause)
                            : nlohmann::ordered_json(nullptr);
  j["wall_time_s"] = wall_time_s;
  return j;
}

}  // namespace quadforce::io
