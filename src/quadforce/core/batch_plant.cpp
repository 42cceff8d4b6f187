#include "quadforce/core/batch_plant.hpp"

#include <stdexcept>

#include "quadforce/core/batch_plant_kernel.hpp"

namespace quadforce {
namespace {

template <bool kLag>
QUADFORCE_LANE_CLONES void step_lanes(const PlantCoefficients<Lanes4>& c,
                                      std::array<VehicleState, kLaneCount>& x,
                                      const std::array<Vec4, kLaneCount>& F, double dt_s) {
  batch_detail::rk4_step_in_lanes<kLag>(c, x, F, dt_s);
}

}  // namespace

bool BatchPlant::compatible(const Plant& first, const Plant& other) {
  return first.tool_at_cg() && other.tool_at_cg() && first.has_lag() == other.has_lag();
}

BatchPlant::BatchPlant(std::span<const Plant* const> plants) {
  if (plants.empty() || plants.size() > kLaneCount) {
    throw std::invalid_argument("BatchPlant: needs 1 to 4 plants");
  }
  for (const Plant* p : plants) {
    if (!compatible(*plants.front(), *p)) {
      throw std::invalid_argument("BatchPlant: plants of different structure in one batch");
    }
  }
  for (std::size_t lane = 0; lane < kLaneCount; ++lane) {
    plants_[lane] = plants[lane < plants.size() ? lane : 0];
  }
  coefficients_ = batch_detail::gather(plants_);
}

void BatchPlant::rk4_step(std::array<VehicleState, kLaneCount>& x,
                          const std::array<Vec4, kLaneCount>& saturated_command_N,
                          double dt_s) const {
  if (plants_[0]->has_lag()) {  // the same in every lane (compatible)
    step_lanes<true>(coefficients_, x, saturated_command_N, dt_s);
  } else {
    step_lanes<false>(coefficients_, x, saturated_command_N, dt_s);
  }
}

}  // namespace quadforce
