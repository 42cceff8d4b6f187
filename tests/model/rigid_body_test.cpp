// Newton-Euler dynamics and the RK4 step: equilibria, analytic motions, conservation laws and
// the integrator's order.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "quadforce/model/plant.hpp"

namespace quadforce {
namespace {

PlantModel free_space_model() {
  PlantModel m;
  m.surface.stiffness_N_per_m = 0.0;  // no surface
  m.surface.point_W_m = Vec3(0.0, 0.0, 1e9);
  return m;
}

VehicleState run(const Plant& plant, VehicleState x, const Vec4& F, double dt, int steps) {
  for (int i = 0; i < steps; ++i) x = plant.rk4_step(x, F, dt);
  return x;
}

TEST(RigidBody, HoverThrustHoldsTheVehicleStill) {
  const Plant plant(free_space_model());
  VehicleState x;
  x.p_W_m = Vec3(1.0, -2.0, 3.0);
  const double each = plant.model().vehicle.mass_kg * plant.model().gravity_m_s2 / 4.0;
  const VehicleState y = run(plant, x, Vec4::Constant(each), 1e-3, 5000);
  EXPECT_LT((y.p_W_m - x.p_W_m).norm(), 1e-12);
  EXPECT_LT(y.v_W_m_s.norm(), 1e-12);
  EXPECT_LT(y.w_B_rad_s.norm(), 1e-15);
  EXPECT_NEAR(std::abs(y.q_WB.w()), 1.0, 1e-15);
}

TEST(RigidBody, FreeFallFollowsTheParabola) {
  PlantModel model = free_space_model();
  model.gravity_m_s2 = 9.81;
  const Plant plant(model);
  VehicleState x;
  x.p_W_m = Vec3(0, 0, 100.0);
  x.v_W_m_s = Vec3(0.5, 0, 2.0);
  const double t = 2.0;
  const VehicleState y = run(plant, x, Vec4::Zero(), 1e-3, 2000);
  // RK4 integrates a quadratic in t exactly: only rounding remains.
  EXPECT_NEAR(y.p_W_m.z(), 100.0 + 2.0 * t - 0.5 * 9.81 * t * t, 1e-9);
  EXPECT_NEAR(y.p_W_m.x(), 0.5 * t, 1e-12);
  EXPECT_NEAR(y.v_W_m_s.z(), 2.0 - 9.81 * t, 1e-10);
}

TEST(RigidBody, TorqueFreeTumblingConservesAngularMomentumAndEnergy) {
  PlantModel model = free_space_model();
  model.vehicle.inertia_kg_m2 = Vec3(0.01, 0.02, 0.025);  // asymmetric: the motion is not trivial
  const Plant plant(model);
  VehicleState x;
  x.w_B_rad_s = Vec3(3.0, 0.2, -1.0);  // near the intermediate axis: tumbles
  const Vec3 J = model.vehicle.inertia_kg_m2;
  const auto momentum_W = [&](const VehicleState& s) {
    return Vec3(s.q_WB.toRotationMatrix() * J.cwiseProduct(s.w_B_rad_s));
  };
  const auto energy = [&](const VehicleState& s) {
    return 0.5 * s.w_B_rad_s.dot(J.cwiseProduct(s.w_B_rad_s));
  };
  const Vec3 L0 = momentum_W(x);
  const double E0 = energy(x);
  const VehicleState y = run(plant, x, Vec4::Zero(), 1e-3, 10000);
  // The body rates change a lot (tumbling), yet L_W and E stay put up to RK4's O(dt^4) error.
  EXPECT_GT((y.w_B_rad_s - x.w_B_rad_s).norm(), 0.1);
  EXPECT_LT((momentum_W(y) - L0).norm() / L0.norm(), 1e-7);
  EXPECT_LT(std::abs(energy(y) - E0) / E0, 1e-7);
}

TEST(RigidBody, Rk4ErrorShrinksWithTheFourthPowerOfTheStep) {
  PlantModel model = free_space_model();
  model.vehicle.inertia_kg_m2 = Vec3(0.01, 0.02, 0.025);
  const Plant plant(model);
  VehicleState x;
  x.w_B_rad_s = Vec3(2.0, 1.0, -1.5);
  x.v_W_m_s = Vec3(0.3, -0.2, 1.0);
  const Vec4 F(3.0, 2.0, 2.5, 2.7);  // unbalanced: thrust and torque couple with the attitude
  const double T = 1.0;
  const VehicleState reference = run(plant, x, F, T / 16384.0, 16384);
  double previous_error = 0.0;
  for (int n : {32, 64, 128}) {
    const VehicleState y = run(plant, x, F, T / n, n);
    const double error = (y.p_W_m - reference.p_W_m).norm() + (y.w_B_rad_s - reference.w_B_rad_s).norm();
    if (previous_error > 0.0) {
      const double ratio = previous_error / error;
      EXPECT_GT(ratio, 13.0) << "n = " << n;  // 2^4 = 16 asymptotically
      EXPECT_LT(ratio, 19.0) << "n = " << n;
    }
    previous_error = error;
  }
}

TEST(RigidBody, QuaternionStaysUnit) {
  const Plant plant(free_space_model());
  VehicleState x;
  x.w_B_rad_s = Vec3(5.0, -3.0, 2.0);
  const VehicleState y = run(plant, x, Vec4::Zero(), 1e-2, 1000);
  EXPECT_NEAR(y.q_WB.norm(), 1.0, 1e-15);
}

// RK4 leaves |q|^2 = 1 + e. With |e| <= kNearUnitNorm2 the step scales q by (3 - |q|^2) / 2,
// whose distance from 1 / |q| is 3 e^2 / 8 plus one rounding: within one ulp of 1.
TEST(RigidBody, FirstOrderRenormalisationIsWithinAnUlpOfDividingByTheNorm) {
  for (double e : {kNearUnitNorm2, -kNearUnitNorm2, 1e-12, -3e-15, 0.0}) {
    const double n2 = 1.0 + e;
    EXPECT_NEAR((3.0 - n2) * 0.5, 1.0 / std::sqrt(n2), 2.3e-16) << "e = " << e;
  }
}

// Small steps take the first-order factor, a violent spin at a long step (|w| dt ~ 4 rad)
// leaves |q| far from 1 and takes the division: both end on the unit sphere.
TEST(RigidBody, QuaternionIsUnitAfterEveryStepNearAndFarFromUnitLength) {
  const Plant plant(free_space_model());
  for (const auto& [w, dt] : {std::pair{Vec3(0.3, -0.2, 0.1), 1e-3}, std::pair{Vec3(300.0, -200.0, 100.0), 1e-2}}) {
    VehicleState x;
    x.w_B_rad_s = w;
    for (int i = 0; i < 100; ++i) {
      x = plant.rk4_step(x, Vec4::Zero(), dt);
      ASSERT_NEAR(x.q_WB.norm(), 1.0, 4.5e-16) << "|w| dt = " << w.norm() * dt << ", step " << i;
    }
  }
}

TEST(RigidBody, MotorLagIsFirstOrder) {
  PlantModel model = free_space_model();
  model.vehicle.rotor.time_constant_s = 0.05;
  const Plant plant(model);
  VehicleState x;  // rotors at rest
  const Vec4 command = Vec4::Constant(4.0);
  const VehicleState y = run(plant, x, command, 1e-3, 100);  // t = 0.1 s = 2 tau
  const double expected = 4.0 * (1.0 - std::exp(-0.1 / 0.05));
  // RK4's local error on x' = -x/tau is (h/tau)^5/120 of x: 100 steps of h/tau = 0.02 on 4 N
  // accumulate at most 100 * 0.02^5 / 120 * 4 N = 1.1e-8 N.
  EXPECT_NEAR(y.rotor_thrust_N[0], expected, 1.1e-8);
}

TEST(RigidBody, ThrustLimitsSaturateEachRotor) {
  PlantModel model = free_space_model();
  model.vehicle.rotor.thrust_min_N = 0.0;
  model.vehicle.rotor.thrust_max_N = 5.0;
  const Plant plant(model);
  const Vec4 s = plant.saturate(Vec4(-1.0, 2.0, 7.0, 5.0));
  EXPECT_EQ(s, Vec4(0.0, 2.0, 5.0, 5.0));
}

/// Newton-Euler written out from its definition with the full rotation matrix and the general
/// contact law: what the plant's scalar derivative must equal.
VehicleStateDerivative newton_euler(const PlantModel& m, const VehicleState& x, const Vec4& F_cmd) {
  const Mat3 R = x.q_WB.toRotationMatrix();
  const ContactState c =
      contact_state(m.surface, m.vehicle.tool_offset_B_m, x.p_W_m, x.v_W_m_s, x.q_WB, x.w_B_rad_s);
  const bool lag = m.vehicle.rotor.time_constant_s > 0.0;
  const RotorMixer mixer(m.vehicle.arm_length_m, m.vehicle.yaw_moment_coefficient_m);
  const Vec4 U = mixer.wrench(lag ? x.rotor_thrust_N : F_cmd);
  const Vec3& J = m.vehicle.inertia_kg_m2;
  const Vec3& w = x.w_B_rad_s;
  VehicleStateDerivative d;
  d.p_dot = x.v_W_m_s;
  d.v_dot = (R.col(2) * U[0] + c.force_W_N) / m.vehicle.mass_kg - m.gravity_m_s2 * Vec3::UnitZ();
  d.q_dot = 0.5 * (x.q_WB * Quat(0.0, w.x(), w.y(), w.z())).coeffs();
  d.w_dot = (U.tail<3>() + c.torque_B_Nm - w.cross(J.cwiseProduct(w))).cwiseQuotient(J);
  if (lag) d.thrust_dot = (F_cmd - x.rotor_thrust_N) / m.vehicle.rotor.time_constant_s;
  return d;
}

TEST(RigidBody, DerivativeInContactIsNewtonEulerWithTheContactWrench) {
  struct Case {
    const char* name;
    Vec3 tool_offset_B_m;
    double yaw_friction_m;
    double motor_lag_s;
  };
  for (const Case& k : {Case{"tool at the centre, yaw friction", Vec3::Zero(), 0.02, 0.0},
                        Case{"tool offset, no friction", Vec3(0.1, -0.05, 0.2), 0.0, 0.0},
                        Case{"tool offset, yaw friction, motor lag", Vec3(0.1, -0.05, 0.2), 0.02,
                             0.03}}) {
    PlantModel m;
    m.vehicle.inertia_kg_m2 = Vec3(0.011, 0.013, 0.024);
    m.vehicle.tool_offset_B_m = k.tool_offset_B_m;
    m.vehicle.rotor.time_constant_s = k.motor_lag_s;
    m.surface.damping_N_s_per_m = 20.0;
    m.surface.yaw_friction_coefficient_m = k.yaw_friction_m;
    VehicleState x;
    x.q_WB = quaternion_from_euler(EulerZYX{0.05, -0.03, 0.7});
    x.v_W_m_s = Vec3(0.02, -0.01, 0.03);
    x.w_B_rad_s = Vec3(0.2, -0.1, 0.4);
    x.rotor_thrust_N = Vec4(2.4, 2.5, 2.6, 2.3);
    // The tool point 4 mm into the ceiling, and moving in: force and torque are both live.
    const Vec3 tool_W = x.q_WB * k.tool_offset_B_m;
    x.p_W_m = Vec3(0.3, -0.2, m.surface.point_W_m.z() + 0.004 - tool_W.z());
    const Vec4 F_cmd(2.5, 2.4, 2.45, 2.55);

    const VehicleStateDerivative expected = newton_euler(m, x, F_cmd);
    const VehicleStateDerivative d = Plant(m).derivative(x, F_cmd);
    const ContactState c = contact_state(m.surface, k.tool_offset_B_m, x.p_W_m, x.v_W_m_s,
                                         x.q_WB, x.w_B_rad_s);
    ASSERT_GT(c.normal_force_N, 4.0) << k.name;
    // Only rounding separates the two: a few ulps of the largest term.
    EXPECT_LT((d.p_dot - expected.p_dot).norm(), 1e-15) << k.name;
    EXPECT_LT((d.v_dot - expected.v_dot).norm(), 1e-13) << k.name;
    EXPECT_LT((d.q_dot - expected.q_dot).norm(), 1e-15) << k.name;
    EXPECT_LT((d.w_dot - expected.w_dot).norm(), 1e-12) << k.name;
    EXPECT_LT((d.thrust_dot - expected.thrust_dot).norm(), 1e-12) << k.name;
    if (k.yaw_friction_m > 0.0 || !k.tool_offset_B_m.isZero()) {
      EXPECT_GT(c.torque_B_Nm.norm(), 1e-3) << k.name;  // the torque path is exercised
    }
  }
}

TEST(RigidBody, YawTorqueSpinsTheVehicleAsEquationTwoSays) {
  const Plant plant(free_space_model());
  const Vec4 U(0.0, 0.0, 0.0, 0.01);  // pure yaw torque (N m)
  const Vec4 F = plant.mixer().rotor_forces(U);
  const VehicleState y = run(plant, VehicleState{}, F, 1e-3, 1000);  // 1 s
  const double Izz = plant.model().vehicle.inertia_kg_m2.z();
  EXPECT_NEAR(y.w_B_rad_s.z(), 0.01 / Izz * 1.0, 1e-9);
}

}  // namespace
}  // namespace quadforce
