#include "quadforce/kinds/paper_controller_params.hpp"

namespace quadforce {

PaperControllerParams paper_controller_params(const Scenario& scenario) {
  PaperControllerParams p;
  p.gains = scenario.gains;
  p.force_control = scenario.force_control;
  p.control_dt_s = scenario.time.control_dt_s;
  const PlantModel& plant = scenario.plant;
  p.model.mass_kg = plant.vehicle.mass_kg;
  p.model.gravity_m_s2 = plant.gravity_m_s2;
  p.model.arm_length_m = plant.vehicle.arm_length_m;
  p.model.yaw_moment_coefficient_m = plant.vehicle.yaw_moment_coefficient_m;
  for (int i = 0; i < 3; ++i) {
    p.model.tool_offset_B_m[i] = plant.vehicle.tool_offset_B_m[i];
    p.model.surface_normal_W[i] = plant.surface.normal_W[i];
  }
  return p;
}

}  // namespace quadforce
