// Four episodes' RK4 steps in SIMD lanes must give, lane by lane, the very bits that Plant
// gives each episode alone: batching is a speed-up, never a change of result.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "quadforce/lanes/rk4_kernel.hpp"

namespace quadforce {
namespace {

/// Four plants that differ in every coefficient the lanes carry: mass, inertia, gravity,
/// ceiling height, stiffness, damping and yaw friction (off in lane 0), motor time constant.
std::vector<PlantModel> four_models(double time_constant_s) {
  std::vector<PlantModel> models(4);
  for (int i = 0; i < 4; ++i) {
    PlantModel& m = models[static_cast<std::size_t>(i)];
    m.vehicle.mass_kg = 1.0 + 0.1 * i;
    m.vehicle.inertia_kg_m2 = Vec3(0.0128 + 0.001 * i, 0.0131, 0.0232 - 0.002 * i);
    m.gravity_m_s2 = 9.81 - 0.01 * i;
    m.ceiling.height_m = 5.0 + 0.001 * i;
    m.ceiling.stiffness_N_per_m = 1000.0 * (i + 1);
    m.ceiling.damping_N_s_per_m = 5.0 * i;
    m.ceiling.yaw_friction_coefficient_m = 0.01 * i;
    m.vehicle.rotor.time_constant_s = time_constant_s * (1.0 + 0.2 * i);
  }
  return models;
}

/// Near the ceiling, tilted and turning: lanes go in and out of contact during the run.
VehicleState start(int lane) {
  VehicleState x;
  x.p_W_m = Vec3(0.01 * lane, -0.02, 4.999 + 0.002 * lane);
  x.v_W_m_s = Vec3(0.001, 0.0, 0.05 - 0.03 * lane);
  x.q_WB = Quat(Eigen::AngleAxisd(0.4 * lane, Vec3::UnitZ()) *
                Eigen::AngleAxisd(0.02, Vec3::UnitX()));
  x.w_B_rad_s = Vec3(0.01, -0.02 * lane, 0.3);
  x.rotor_thrust_N = Vec4::Constant(2.6 + 0.1 * lane);
  return x;
}

/// A command that varies per lane and over time, so that contact comes and goes.
Vec4 command(int lane, int step) {
  const double t = 1e-3 * step;
  return Vec4(2.5, 2.6, 2.55, 2.7) * (1.0 + 0.05 * lane) +
         Vec4::Constant(0.4 * std::sin(6.0 * t + lane));
}

std::vector<std::uint64_t> bits(const VehicleState& x) {
  std::vector<std::uint64_t> b;
  const auto add = [&b](const auto& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) b.push_back(std::bit_cast<std::uint64_t>(v[i]));
  };
  add(x.p_W_m);
  add(x.v_W_m_s);
  add(x.q_WB.coeffs());
  add(x.w_B_rad_s);
  add(x.rotor_thrust_N);
  return b;
}

/// The lanes' RK4 kernel, compiled into this file for the baseline instruction set (SSE2: what
/// target_clones' default copy is on a CPU without AVX2); the AVX2 copy that Simulator::run_batch
/// dispatches to is compared with single runs in tests/scenarios/batch_run_test.cpp.
void expect_lanes_equal_single_runs(double time_constant_s, std::size_t lanes) {
  const std::vector<PlantModel> models = four_models(time_constant_s);
  std::vector<Plant> plants;
  for (std::size_t i = 0; i < lanes; ++i) plants.emplace_back(models[i]);
  std::vector<const Plant*> pointers;
  for (const Plant& p : plants) pointers.push_back(&p);
  std::array<const Plant*, kLaneCount> lane_plants;
  for (std::size_t i = 0; i < kLaneCount; ++i) lane_plants[i] = pointers[i < lanes ? i : 0];
  const PlantCoefficients<Lanes4> coefficients = batch_detail::gather(lane_plants);

  std::array<VehicleState, kLaneCount> x_batch;
  std::vector<VehicleState> x_single(lanes);
  for (std::size_t i = 0; i < kLaneCount; ++i) x_batch[i] = start(static_cast<int>(i));
  for (std::size_t i = 0; i < lanes; ++i) x_single[i] = x_batch[i];

  int contact_steps = 0;
  for (int step = 0; step < 3000; ++step) {
    std::array<Vec4, kLaneCount> F;
    for (std::size_t i = 0; i < kLaneCount; ++i) {
      F[i] = plants[i < lanes ? i : 0].saturate(command(static_cast<int>(i), step));
    }
    if (time_constant_s > 0.0) {
      batch_detail::rk4_step_in_lanes<true>(coefficients, x_batch, F, 1e-3);
    } else {
      batch_detail::rk4_step_in_lanes<false>(coefficients, x_batch, F, 1e-3);
    }
    for (std::size_t i = 0; i < lanes; ++i) {
      x_single[i] = plants[i].rk4_step(x_single[i], F[i], 1e-3);
      ASSERT_EQ(bits(x_batch[i]), bits(x_single[i])) << "lane " << i << ", step " << step;
      if (x_single[i].p_W_m.z() > models[i].ceiling.height_m) ++contact_steps;
    }
  }
  // The comparison covered both sides of the contact switch.
  EXPECT_GT(contact_steps, 100);
  EXPECT_LT(contact_steps, 3000 * static_cast<int>(lanes) - 100);
}

TEST(LanesRk4, FourLanesGiveTheBitsOfFourSingleRuns) { expect_lanes_equal_single_runs(0.0, 4); }

TEST(LanesRk4, FourLanesWithMotorLagGiveTheBitsOfFourSingleRuns) {
  expect_lanes_equal_single_runs(0.02, 4);
}

TEST(LanesRk4, APartBatchFillsTheRestWithTheFirstPlant) {
  expect_lanes_equal_single_runs(0.0, 2);
}

}  // namespace
}  // namespace quadforce
