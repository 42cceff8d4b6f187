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
/// surface height, stiffness, damping and spin friction (off in lane 0), motor time constant.
/// With `other_normals`, the surfaces differ in normal too: lane 0 the ceiling, lanes 1 and 2
/// ceilings inclined by 0.3 rad about y and -0.2 rad about x, lane 3 a wall ahead along +x.
std::vector<PlantModel> four_models(double time_constant_s, bool other_normals = false) {
  std::vector<PlantModel> models(4);
  for (int i = 0; i < 4; ++i) {
    PlantModel& m = models[static_cast<std::size_t>(i)];
    m.vehicle.mass_kg = 1.0 + 0.1 * i;
    m.vehicle.inertia_kg_m2 = Vec3(0.0128 + 0.001 * i, 0.0131, 0.0232 - 0.002 * i);
    m.gravity_m_s2 = 9.81 - 0.01 * i;
    m.surface.point_W_m = Vec3(0.0, 0.0, 5.0 + 0.001 * i);
    m.surface.stiffness_N_per_m = 1000.0 * (i + 1);
    m.surface.damping_N_s_per_m = 5.0 * i;
    m.surface.yaw_friction_coefficient_m = 0.01 * i;
    m.vehicle.rotor.time_constant_s = time_constant_s * (1.0 + 0.2 * i);
  }
  if (other_normals) {
    // Each plane passes through its lane's start point, so that contact comes and goes.
    models[1].surface.normal_W = Vec3(std::sin(0.3), 0.0, -std::cos(0.3));
    models[1].surface.point_W_m = Vec3(0.01, -0.02, 5.0);
    models[2].surface.normal_W = Vec3(0.0, std::sin(-0.2), -std::cos(-0.2));
    models[2].surface.point_W_m = Vec3(0.02, -0.02, 5.003);
    models[3].surface.normal_W = Vec3(-1.0, 0.0, 0.0);
    models[3].surface.point_W_m = Vec3(0.0305, 0.0, 0.0);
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
/// target_clones' default copy is on a CPU without AVX2); the AVX2 copy that CompiledLaw::simulate_lanes
/// dispatches to is compared with single runs in tests/engine/batch_run_test.cpp.
void expect_lanes_equal_single_runs(double time_constant_s, std::size_t lanes,
                                    bool other_normals = false) {
  const std::vector<PlantModel> models = four_models(time_constant_s, other_normals);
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
      const Vec3 z_W_in_B = rotation_of(x_single[i].q_WB).row(2).transpose();
      if (plants[i].contact(x_single[i], z_W_in_B).penetration_m > 0.0) ++contact_steps;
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

TEST(LanesRk4, FourSurfaceNormalsGiveTheBitsOfFourSingleRuns) {
  // A ceiling, two inclined planes and a wall in one batch: the normal is a number per lane.
  expect_lanes_equal_single_runs(0.0, 4, true);
  expect_lanes_equal_single_runs(0.02, 4, true);
}

TEST(LanesRk4, APartBatchFillsTheRestWithTheFirstPlant) {
  expect_lanes_equal_single_runs(0.0, 2);
}

}  // namespace
}  // namespace quadforce
