// The ceiling: a unilateral spring-damper at the tool point.
#include <gtest/gtest.h>

#include <cmath>

#include "quadforce/model/surface.hpp"

namespace quadforce {
namespace {

CeilingParams ceiling(double k, double c) {
  CeilingParams p;
  p.height_m = 5.0;
  p.stiffness_N_per_m = k;
  p.damping_N_s_per_m = c;
  return p;
}

TEST(Contact, ForceIsStiffnessTimesPenetration) {
  const CeilingParams p = ceiling(1000.0, 0.0);
  for (double depth : {1e-6, 1e-3, 5e-3, 0.02}) {
    const ContactState c = ceiling_contact(p, Vec3::Zero(), Vec3(0, 0, 5.0 + depth), Vec3::Zero(),
                                           Mat3::Identity(), Vec3::Zero());
    EXPECT_NEAR(c.normal_force_N, 1000.0 * depth, 1e-9);
    EXPECT_DOUBLE_EQ(c.force_W_N.z(), -c.normal_force_N);  // pushes the vehicle down
    EXPECT_NEAR(c.penetration_m, depth, 1e-12);
  }
}

TEST(Contact, NoForceBelowTheCeiling) {
  const ContactState c = ceiling_contact(ceiling(1000.0, 50.0), Vec3::Zero(), Vec3(0, 0, 4.999),
                                         Vec3(0, 0, 3.0), Mat3::Identity(), Vec3::Zero());
  EXPECT_EQ(c.normal_force_N, 0.0);
  EXPECT_EQ(c.force_W_N, Vec3::Zero());
}

TEST(Contact, DampingNeverMakesTheCeilingPull) {
  // Leaving fast while slightly inside: k d + c d_dot < 0, but the ceiling cannot pull.
  const ContactState leaving = ceiling_contact(ceiling(1000.0, 100.0), Vec3::Zero(),
                                               Vec3(0, 0, 5.001), Vec3(0, 0, -1.0),
                                               Mat3::Identity(), Vec3::Zero());
  EXPECT_EQ(leaving.normal_force_N, 0.0);
  const ContactState entering = ceiling_contact(ceiling(1000.0, 100.0), Vec3::Zero(),
                                                Vec3(0, 0, 5.001), Vec3(0, 0, 0.1),
                                                Mat3::Identity(), Vec3::Zero());
  EXPECT_NEAR(entering.normal_force_N, 1.0 + 10.0, 1e-9);
}

TEST(Contact, ToolOffsetMovesTheContactPointAndCreatesATorque) {
  const CeilingParams p = ceiling(1000.0, 0.0);
  // Tool 0.1 m above the centre and 0.05 m forward: touches when z + 0.1 > 5.
  const Vec3 tool(0.05, 0.0, 0.1);
  const ContactState c = ceiling_contact(p, tool, Vec3(0, 0, 4.902), Vec3::Zero(),
                                         Mat3::Identity(), Vec3::Zero());
  EXPECT_NEAR(c.normal_force_N, 2.0, 1e-9);
  // r x F with r = (0.05, 0, 0.1), F = (0, 0, -2): torque y = -(0.05 * -2) = +0.1 (nose down).
  EXPECT_NEAR(c.torque_B_Nm.y(), 0.1, 1e-12);
}

TEST(Contact, YawFrictionOpposesTheYawRateAndIsSmoothThroughZero) {
  CeilingParams p = ceiling(1000.0, 0.0);
  p.yaw_friction_coefficient_m = 0.02;
  p.yaw_friction_rate_scale_rad_s = 0.1;
  const auto torque_z = [&](double r) {
    return ceiling_contact(p, Vec3::Zero(), Vec3(0, 0, 5.005), Vec3::Zero(), Mat3::Identity(),
                           Vec3(0, 0, r))
        .torque_B_Nm.z();
  };
  const double f_n = 5.0;
  EXPECT_NEAR(torque_z(2.0), -0.02 * f_n * std::tanh(20.0), 1e-12);
  EXPECT_NEAR(torque_z(-2.0), 0.02 * f_n * std::tanh(20.0), 1e-12);
  EXPECT_EQ(torque_z(0.0), 0.0);
  EXPECT_NEAR(torque_z(1e-4), -0.02 * f_n * 1e-3, 1e-8);  // linear near zero, no jump
}

}  // namespace
}  // namespace quadforce
