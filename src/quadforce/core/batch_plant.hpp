// Four episodes' RK4 steps at once, one per SIMD lane (see lanes.hpp): the same equations as
// Plant, instantiated on Lanes4, with each lane's parameters, on VehicleStates. (The batch loop,
// Simulator::run_lanes, keeps its states in lanes and calls the same kernel directly.)
#pragma once

#include <array>
#include <span>

#include "quadforce/core/rigid_body.hpp"

namespace quadforce {

class BatchPlant {
 public:
  /// Whether a plant can share a batch with `first`: the same motor-lag setting, and both tools
  /// at the centre of gravity (the contact the lanes implement).
  static bool compatible(const Plant& first, const Plant& other);

  /// 1 to kLaneCount mutually compatible plants (throws std::invalid_argument otherwise). Lanes
  /// beyond their number repeat the first plant and are ignored.
  explicit BatchPlant(std::span<const Plant* const> plants);

  /// x[i] <- Plant::rk4_step(x[i], saturated_command_N[i], dt_s) for every lane, bit for bit.
  void rk4_step(std::array<VehicleState, kLaneCount>& x,
                const std::array<Vec4, kLaneCount>& saturated_command_N, double dt_s) const;

 private:
  std::array<const Plant*, kLaneCount> plants_;
  PlantCoefficients<Lanes4> coefficients_;
};

}  // namespace quadforce
