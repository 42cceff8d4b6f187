// The lanes' RK4: Simulator::run_loop's physics step (in lanes, or for one episode with
// T = double), for the files that compile it once per instruction set (engine/run_loops.cpp, the
// benchmark) and for the test that runs it compiled for the baseline instruction set. Private:
// its Lanes4 values must stay inside functions compiled for one instruction set.
#pragma once

#include <array>
#include <type_traits>

#include "quadforce/lanes/lanes4.hpp"
#include "quadforce/model/plant_rates.hpp"
#include "quadforce/model/plant.hpp"

// `batch_detail`: the lanes' kernel (pack and unpack a lane, the RK4 step on lane states), an
// implementation detail of the engine's loops and of the batches they run.
namespace quadforce::batch_detail {

constexpr std::size_t kLanes = kLaneCount;

template <bool kLag>
using LaneState = FlatState<Lanes4, kLag>;

/// The flat states of kLanesOf<T> vehicle states, one per lane (for double, the state's own).
template <class T, bool kLag>
inline FlatState<T, kLag> pack(const std::array<VehicleState, kLanesOf<T>>& x) {
  if constexpr (kIsLanes<T>) {
    FlatState<T, kLag> s;
    for (std::size_t lane = 0; lane < kLanesOf<T>; ++lane) {
      const FlatState<double, kLag> one = Plant::flatten<kLag>(x[lane]);
      for (std::size_t i = 0; i < one.size(); ++i) s[i][lane] = one[i];
    }
    return s;
  } else {
    return Plant::flatten<kLag>(x[0]);
  }
}

/// The lane form of a U or F: element j of lane i is v[i][j].
inline void pack4(const std::array<Vec4, kLanes>& v, Lanes4 (&out)[4]) {
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    for (int j = 0; j < 4; ++j) out[j][lane] = v[lane][j];
  }
}

/// Lane i of every coefficient is plants[i]'s.
inline PlantCoefficients<Lanes4> gather(const std::array<const Plant*, kLanes>& plants) {
  return gather_lanes<PlantCoefficients>(plants,
                                         [](const Plant& p) -> auto& { return p.coefficients(); });
}

/// Lane `lane` of a flat state as a VehicleState; held_thrust_N: that lane's held command
/// (the rotor thrust without lag).
template <class T, bool kLag>
inline VehicleState lane_of(const FlatState<T, kLag>& s, std::size_t lane,
                            const Vec4& held_thrust_N) {
  FlatState<double, kLag> one;
  for (std::size_t i = 0; i < one.size(); ++i) one[i] = lane_value(s[i], lane);
  return Plant::unflatten<kLag>(one, held_thrust_N);
}

/// Which branch of the contact law a loop compiles (contact_wrench<kCeiling>): chosen at each
/// call, or fixed for the whole loop when the loop knows its surfaces (the simulator's plain
/// loops: every lane a ceiling, or not).
enum class ContactBranch { kPerCall, kCeiling, kGeneral };

/// The RK4 step of lane states x with commands F held, lane i with c's lane i. held_U:
/// rotor_wrench of F, used without lag (with lag each stage forms its wrench from its thrust
/// states). `anchors`: the friction anchors held over the step (the general branch), or null.
template <class T, bool kLag, ContactBranch kBranch = ContactBranch::kPerCall>
[[gnu::always_inline]] inline FlatState<T, kLag> rk4_lane_step(
    const PlantCoefficients<T>& c, const FlatState<T, kLag>& x, const T (&F)[4],
    const T (&held_U)[4], double dt_s, const FrictionAnchors<T>* anchors = nullptr) {
  // Inlined into every stage (GCC would otherwise call the law out of line).
  const auto contact = [&c, anchors](auto ceiling) {
    return [&c, anchors](const FlatState<T, kLag>& s,
                         const T (&z_W_in_B)[3]) __attribute__((always_inline)) {
      constexpr bool kCeiling = decltype(ceiling)::value;
      return environment_wrench<kCeiling>(
          c, ToolOffset{}, 0u, s, z_W_in_B,
          kCeiling ? static_cast<const FrictionAnchors<T>*>(nullptr) : anchors);
    };  // lanes: tool at the CG
  };
  if constexpr (kBranch == ContactBranch::kCeiling) {
    return rk4_rates_step<T, kLag>(c, x, F, held_U, dt_s, contact(std::true_type{}));
  } else if constexpr (kBranch == ContactBranch::kGeneral) {
    return rk4_rates_step<T, kLag>(c, x, F, held_U, dt_s, contact(std::false_type{}));
  } else {
    if (is_plain_ceiling(c)) {
      return rk4_rates_step<T, kLag>(c, x, F, held_U, dt_s, contact(std::true_type{}));
    }
    return rk4_rates_step<T, kLag>(c, x, F, held_U, dt_s, contact(std::false_type{}));
  }
}

/// x[i] <- the RK4 step of lane i: c's lane i, command F[i].
template <bool kLag>
[[gnu::always_inline]] inline void rk4_step_in_lanes(const PlantCoefficients<Lanes4>& c,
                                                     std::array<VehicleState, kLanes>& x,
                                                     const std::array<Vec4, kLanes>& F,
                                                     double dt_s) {
  Lanes4 F_lanes[4];
  pack4(F, F_lanes);
  Lanes4 held_U[4] = {};
  if constexpr (!kLag) rotor_wrench(c, F_lanes, held_U);
  const LaneState<kLag> y = rk4_lane_step<Lanes4, kLag>(c, pack<Lanes4, kLag>(x), F_lanes, held_U, dt_s);
  for (std::size_t lane = 0; lane < kLanes; ++lane) x[lane] = lane_of<Lanes4, kLag>(y, lane, F[lane]);
}

}  // namespace quadforce::batch_detail
