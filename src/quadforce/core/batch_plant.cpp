#include "quadforce/core/batch_plant.hpp"

#include <stdexcept>

#include "quadforce/core/batch_plant_kernel.hpp"

namespace quadforce {
namespace {

// On x86-64, compiled for AVX2 and for the baseline, chosen at load time by the CPU. Plain
// AVX2, not x86-64-v3: without FMA nothing can be contracted, so every lane keeps Plant's
// bits. Elsewhere, one copy for the build's own instruction set.
#if defined(__x86_64__) && defined(__GNUC__)
#define QUADFORCE_LANE_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define QUADFORCE_LANE_CLONES
#endif

template <bool kLag>
QUADFORCE_LANE_CLONES void step_lanes(
    const PlantCoefficients<Lanes4>& c, const std::array<const Plant*, kLaneCount>& plants,
    std::array<VehicleState, kLaneCount>& x, const std::array<Vec4, kLaneCount>& F,
    double dt_s) {
  batch_detail::rk4_step_in_lanes<kLag>(c, plants, x, F, dt_s);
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
    step_lanes<true>(coefficients_, plants_, x, saturated_command_N, dt_s);
  } else {
    step_lanes<false>(coefficients_, plants_, x, saturated_command_N, dt_s);
  }
}

}  // namespace quadforce
