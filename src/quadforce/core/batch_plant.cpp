#include "quadforce/core/batch_plant.hpp"

#include <stdexcept>

namespace quadforce {
namespace {

constexpr std::size_t kLanes = kLaneCount;

template <bool kLag>
using LaneState = FlatState<Lanes4, kLag>;

template <bool kLag>
LaneState<kLag> pack(const std::array<VehicleState, kLanes>& x) {
  LaneState<kLag> s;
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    const FlatState<double, kLag> one = Plant::flatten<kLag>(x[lane]);
    for (std::size_t i = 0; i < one.size(); ++i) s[i][lane] = one[i];
  }
  return s;
}

/// The lane form of a U or F: element j of lane i is v[i][j].
void pack4(const std::array<Vec4, kLanes>& v, Lanes4 (&out)[4]) {
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    for (int j = 0; j < 4; ++j) out[j][lane] = v[lane][j];
  }
}

// Compiled for AVX2 and for the baseline, chosen at load time by the CPU. Plain AVX2, not
// x86-64-v3: without FMA nothing can be contracted, so every lane keeps Plant's bits.
template <bool kLag>
__attribute__((target_clones("avx2", "default"))) void step_lanes(
    const PlantCoefficients<Lanes4>& c, const std::array<const Plant*, kLanes>& plants,
    std::array<VehicleState, kLanes>& x, const std::array<Vec4, kLanes>& F, double dt_s) {
  Lanes4 F_lanes[4];
  pack4(F, F_lanes);
  std::array<Vec4, kLanes> held_U;
  if constexpr (!kLag) {
    for (std::size_t lane = 0; lane < kLanes; ++lane) held_U[lane] = plants[lane]->mixer().wrench(F[lane]);
  }
  const auto wrench = [&](const LaneState<kLag>& s, Lanes4 (&U)[4]) {
    if constexpr (kLag) {
      std::array<Vec4, kLanes> u;
      for (std::size_t lane = 0; lane < kLanes; ++lane) {
        u[lane] = plants[lane]->mixer().wrench(
            Vec4(s[13][lane], s[14][lane], s[15][lane], s[16][lane]));
      }
      pack4(u, U);
    } else {
      (void)s;
      pack4(held_U, U);
    }
  };
  const auto contact = [&c](const LaneState<kLag>& s, const Lanes4 (&z_W_in_B)[3]) {
    return ceiling_wrench_at_cg(c.ceiling, s[2], s[5], z_W_in_B, s[10], s[11], s[12]);
  };
  const LaneState<kLag> y =
      rk4_rates_step<Lanes4, kLag>(c, pack<kLag>(x), F_lanes, dt_s, wrench, contact);
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    FlatState<double, kLag> one;
    for (std::size_t i = 0; i < one.size(); ++i) one[i] = y[i][lane];
    x[lane] = Plant::unflatten<kLag>(one, F[lane]);
  }
}

}  // namespace

bool BatchPlant::compatible(const Plant& first, const Plant& other) {
  return first.tool_at_cg() && other.tool_at_cg() && first.has_lag() == other.has_lag();
}

BatchPlant::BatchPlant(std::span<const Plant* const> plants) {
  if (plants.empty() || plants.size() > kLanes) {
    throw std::invalid_argument("BatchPlant: needs 1 to 4 plants");
  }
  for (const Plant* p : plants) {
    if (!compatible(*plants.front(), *p)) {
      throw std::invalid_argument("BatchPlant: plants of different structure in one batch");
    }
  }
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    plants_[lane] = plants[lane < plants.size() ? lane : 0];
    // Gather lane `lane` of every coefficient, in the one order for_each_coefficient visits.
    PlantCoefficients<double> one = plants_[lane]->coefficients();
    double values[32];
    std::size_t n = 0;
    for_each_coefficient(one, [&](double& v) { values[n++] = v; });
    n = 0;
    for_each_coefficient(coefficients_, [&](Lanes4& v) { v[lane] = values[n++]; });
  }
  has_lag_ = plants.front()->has_lag();
}

void BatchPlant::rk4_step(std::array<VehicleState, kLanes>& x,
                          const std::array<Vec4, kLanes>& saturated_command_N,
                          double dt_s) const {
  if (has_lag_) {
    step_lanes<true>(coefficients_, plants_, x, saturated_command_N, dt_s);
  } else {
    step_lanes<false>(coefficients_, plants_, x, saturated_command_N, dt_s);
  }
}

}  // namespace quadforce
