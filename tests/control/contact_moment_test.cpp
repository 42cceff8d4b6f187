// The contact moment's compensation (control/contact_moment.hpp): by hand for a ceiling and a
// wall, and against the plant's own contact torque at a tilted attitude, which it cancels.
#include <gtest/gtest.h>

#include <cmath>

#include "quadforce/control/contact_moment.hpp"
#include "quadforce/model/math.hpp"
#include "quadforce/model/surface.hpp"

namespace quadforce {
namespace {

ContactMomentCoefficients<double> model(double rx, double ry, double rz, double nx, double ny,
                                        double nz) {
  return {{rx, ry, rz}, {nx, ny, nz}};
}

TEST(ContactMoment, ACeilingPressedAheadAndAboveTheCentreIsCounteredInPitch) {
  // r = (0.05, 0, 0.1) m, level: the ceiling's 5 N pushes down, F_B = (0, 0, -5) N, whose
  // moment r x F = (0, 0.05 * 5, 0) = (0, 0.25, 0) N m pitches the nose up... and back: the
  // compensation is (0, -0.25, 0).
  const double level[4] = {0.0, 0.0, 0.0, 1.0};
  double tau[3];
  contact_moment_feedforward(model(0.05, 0.0, 0.1, 0.0, 0.0, -1.0), level, 5.0, tau);
  EXPECT_EQ(tau[0], 0.0);
  EXPECT_NEAR(tau[1], -0.25, 1e-15);
  EXPECT_EQ(tau[2], 0.0);
  // A yaw does not change a vertical normal in body axes.
  const double yawed[4] = {0.0, 0.0, std::sin(0.6), std::cos(0.6)};
  contact_moment_feedforward(model(0.05, 0.0, 0.1, 0.0, 0.0, -1.0), yawed, 5.0, tau);
  EXPECT_NEAR(tau[1], -0.25, 1e-15);
  EXPECT_NEAR(tau[0], 0.0, 1e-15);
  // No force, no moment; a tool at the centre, none either.
  contact_moment_feedforward(model(0.05, 0.0, 0.1, 0.0, 0.0, -1.0), level, 0.0, tau);
  EXPECT_EQ(std::abs(tau[0]) + std::abs(tau[1]) + std::abs(tau[2]), 0.0);
  contact_moment_feedforward(model(0.0, 0.0, 0.0, 0.0, 0.0, -1.0), level, 5.0, tau);
  EXPECT_EQ(std::abs(tau[0]) + std::abs(tau[1]) + std::abs(tau[2]), 0.0);
}

TEST(ContactMoment, AWallPressedByAToolAboveTheCentreIsCounteredInPitch) {
  // A wall ahead (normal -x_W), level: F_B = (-5, 0, 0) N at r = (0.3, 0, 0.1) m, moment
  // r x F = (0, 0.1 * -5, 0) = (0, -0.5, 0) N m; the compensation (0, 0.5, 0).
  const double level[4] = {0.0, 0.0, 0.0, 1.0};
  double tau[3];
  contact_moment_feedforward(model(0.3, 0.0, 0.1, -1.0, 0.0, 0.0), level, 5.0, tau);
  EXPECT_NEAR(tau[0], 0.0, 1e-15);
  EXPECT_NEAR(tau[1], 0.5, 1e-15);
  EXPECT_NEAR(tau[2], 0.0, 1e-15);
}

TEST(ContactMoment, ItCancelsThePlantsContactTorqueAtATiltedAttitude) {
  // The plant's contact law (frictionless, no spin friction) at a tool pressed into an inclined
  // plane by a vehicle tilted in roll, pitch and yaw: the compensation from the same normal
  // force is the exact opposite of the torque the surface applies.
  SurfaceParams surface;
  surface.normal_W = Vec3(0.3, -0.2, -1.0).normalized();
  surface.point_W_m = Vec3(0.0, 0.0, 5.0);
  surface.stiffness_N_per_m = 1000.0;
  const Vec3 r_B(0.05, -0.03, 0.1);
  const Quat q = (Eigen::AngleAxisd(0.4, Vec3::UnitZ()) * Eigen::AngleAxisd(0.1, Vec3::UnitY()) *
                  Eigen::AngleAxisd(-0.07, Vec3::UnitX()))
                     .normalized();
  // The centre placed so that the tool is 4 mm into the plane.
  const Vec3 tool_W = surface.point_W_m - 0.004 * surface.normal_W;
  const Vec3 p_W = tool_W - q * r_B;
  const ContactState c = contact_state(surface, r_B, p_W, Vec3::Zero(), q, Vec3::Zero());
  ASSERT_NEAR(c.normal_force_N, 4.0, 1e-9);
  const double qa[4] = {q.x(), q.y(), q.z(), q.w()};
  double tau[3];
  contact_moment_feedforward(model(r_B.x(), r_B.y(), r_B.z(), surface.normal_W.x(),
                                   surface.normal_W.y(), surface.normal_W.z()),
                             qa, c.normal_force_N, tau);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(tau[i] + c.torque_B_Nm[i], 0.0, 1e-14) << i;
  EXPECT_GT(c.torque_B_Nm.norm(), 0.1);  // a torque worth cancelling
}

}  // namespace
}  // namespace quadforce
