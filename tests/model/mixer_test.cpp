// The rotor matrix of eq. (2) against the wrench the rotors physically produce.
#include <gtest/gtest.h>

#include "quadforce/model/vehicle.hpp"

namespace quadforce {
namespace {

// Wrench of rotor forces computed from first principles: positions r_i, thrust along +z_B,
// reaction torque -C F (front/back) or +C F (right/left) about z_B.
Vec4 physical_wrench(const Vec4& F, double l, double C) {
  const Vec3 r[4] = {{l, 0, 0}, {-l, 0, 0}, {0, -l, 0}, {0, l, 0}};
  const double spin[4] = {-1.0, -1.0, 1.0, 1.0};
  Vec3 torque = Vec3::Zero();
  double thrust = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Vec3 force(0.0, 0.0, F[i]);
    torque += r[i].cross(force) + Vec3(0.0, 0.0, spin[i] * C * F[i]);
    thrust += F[i];
  }
  return {thrust, torque.x(), torque.y(), torque.z()};
}

TEST(RotorMixer, MixingThenSummingRotorWrenchesReturnsU) {
  const double l = 0.25;
  const double C = 0.0383;
  const RotorMixer mixer(l, C);
  const Vec4 cases[] = {{9.81, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1},
                        {12.3, -0.7, 0.4, 0.05}, {-3.0, 2.0, -5.0, -0.2}};
  for (const Vec4& U : cases) {
    const Vec4 F = mixer.rotor_forces(U);
    const Vec4 back = physical_wrench(F, l, C);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(back[i], U[i], 1e-12 * (1.0 + U.norm())) << U.transpose();
    EXPECT_LT((mixer.wrench(F) - back).norm(), 1e-12 * (1.0 + U.norm()));
  }
}

TEST(RotorMixer, RotorMatrixIsEquationTwo) {
  const RotorMixer mixer(0.25, 0.04);
  Mat4 expected;
  expected << 0.25, 0, -2.0, -6.25,  //
      0.25, 0, 2.0, -6.25,           //
      0.25, -2.0, 0, 6.25,           //
      0.25, 2.0, 0, 6.25;
  EXPECT_TRUE(mixer.rotor_matrix().isApprox(expected, 1e-15));
  EXPECT_TRUE((mixer.allocation_matrix() * mixer.rotor_matrix()).isIdentity(1e-14));
}

TEST(RotorMixer, PositiveTorquesLiftTheRotorThatTheConventionPredicts) {
  const RotorMixer mixer(0.25, 0.0383);
  // Positive roll (about +x, y left) lowers the right side: the left rotor pushes harder.
  const Vec4 roll = mixer.rotor_forces({0, 1, 0, 0});
  EXPECT_GT(roll[kLeft], roll[kRight]);
  // Positive pitch (about +y) is nose down: the back rotor pushes harder.
  const Vec4 pitch = mixer.rotor_forces({0, 0, 1, 0});
  EXPECT_GT(pitch[kBack], pitch[kFront]);
}

}  // namespace
}  // namespace quadforce
