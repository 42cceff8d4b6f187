// The body of BatchPlant::rk4_step, for its .cpp (which compiles it once per instruction set)
// and for the test that runs it compiled for the baseline instruction set. Not for other use:
// it passes Lanes4 by value, whose ABI differs with and without AVX.
#pragma once

#include <array>

#include "quadforce/core/plant_rates.hpp"
#include "quadforce/core/rigid_body.hpp"

namespace quadforce::batch_detail {

constexpr std::size_t kLanes = kLaneCount;

template <bool kLag>
using LaneState = FlatState<Lanes4, kLag>;

template <bool kLag>
inline LaneState<kLag> pack(const std::array<VehicleState, kLanes>& x) {
  LaneState<kLag> s;
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    const FlatState<double, kLag> one = Plant::flatten<kLag>(x[lane]);
    for (std::size_t i = 0; i < one.size(); ++i) s[i][lane] = one[i];
  }
  return s;
}

/// The lane form of a U or F: element j of lane i is v[i][j].
inline void pack4(const std::array<Vec4, kLanes>& v, Lanes4 (&out)[4]) {
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    for (int j = 0; j < 4; ++j) out[j][lane] = v[lane][j];
  }
}

/// Lane i of every coefficient is plants[i]'s.
inline PlantCoefficients<Lanes4> gather(const std::array<const Plant*, kLanes>& plants) {
  PlantCoefficients<Lanes4> lanes;
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    for_each_coefficient(lanes, plants[lane]->coefficients(),
                         [lane](Lanes4& v, const double& one) { v[lane] = one; });
  }
  return lanes;
}

/// x[i] <- the RK4 step of lane i: plants[i]'s mixer, c's lane i, command F[i].
template <bool kLag>
[[gnu::always_inline]] inline void rk4_step_in_lanes(
    const PlantCoefficients<Lanes4>& c, const std::array<const Plant*, kLanes>& plants,
    std::array<VehicleState, kLanes>& x, const std::array<Vec4, kLanes>& F, double dt_s) {
  Lanes4 F_lanes[4];
  pack4(F, F_lanes);
  std::array<Vec4, kLanes> held_U;
  if constexpr (!kLag) {
    for (std::size_t lane = 0; lane < kLanes; ++lane) {
      held_U[lane] = plants[lane]->mixer().wrench(F[lane]);
    }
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

}  // namespace quadforce::batch_detail
