// The horizontal position loop's law (control/position_loop.hpp): its frame conversion and
// tilt limit against the rigid-body geometry, and its anti-windup. Whole runs:
// tests/engine/position_control_test.cpp.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <utility>

#include "quadforce/control/position_loop.hpp"
#include "quadforce/model/math.hpp"

namespace quadforce {
namespace {

/// The horizontal acceleration (world x, y; m/s^2) of a thrust whose vertical part holds
/// m g, at attitude (roll, pitch, yaw) with R_WB = Rz Ry Rx.
std::array<double, 2> horizontal_acceleration(double roll, double pitch, double yaw, double g) {
  const Mat3 R = rotation_of(quaternion_from_euler(EulerZYX{roll, pitch, yaw}));
  const Vec3 z_B = R.col(2);
  return {g * z_B.x() / z_B.z(), g * z_B.y() / z_B.z()};
}

TEST(PositionLoop, TheAttitudeItAsksForGivesItsAccelerationAtAnyYaw) {
  PositionLoopParams p;
  p.gains = {1.0, 0.0, 0.0};
  p.max_tilt_rad = 1.2;  // no clipping below
  const double g = 9.81;
  const PositionLoopCoefficients<double> c = position_loop_coefficients(p, g);
  for (double yaw : {0.0, 0.4, kPi / 2.0, -2.5, 7.0}) {
    for (const auto& [ex, ey] : {std::pair{0.5, 0.0}, {0.0, -0.7}, {1.5, 2.0}, {-3.0, 0.2}}) {
      PositionLoopMemory<double> m{};
      const PositionLoopOutput<double> o =
          position_law(c, m, PositionSignals<double>{ex, ey, 0.0, 0.0, 0.0, 0.0, yaw}, 1e-3);
      ASSERT_DOUBLE_EQ(o.ax_m_s2, ex);  // kp = 1, no limit reached
      ASSERT_DOUBLE_EQ(o.ay_m_s2, ey);
      const std::array<double, 2> a = horizontal_acceleration(o.roll_ref_rad, o.pitch_ref_rad, yaw, g);
      EXPECT_NEAR(a[0], ex, 1e-12) << "yaw " << yaw;
      EXPECT_NEAR(a[1], ey, 1e-12) << "yaw " << yaw;
    }
  }
}

TEST(PositionLoop, TheTiltLimitKeepsTheDirectionAndFreezesTheIntegral) {
  PositionLoopParams p;
  p.gains = {4.0, 1.0, 2.8};
  p.max_tilt_rad = 0.3;
  const double g = 9.81;
  const PositionLoopCoefficients<double> c = position_loop_coefficients(p, g);
  PositionLoopMemory<double> m{0.25, -0.5};
  const PositionSignals<double> s{10.0, 5.0, 0.0, 0.0, 0.0, 0.0, 0.8};  // far beyond the limit
  const PositionLoopOutput<double> o = position_law(c, m, s, 1e-3);
  // The tilt of the attitude asked for is the limit: cos(tilt) = cos(roll) cos(pitch).
  EXPECT_NEAR(std::cos(o.roll_ref_rad) * std::cos(o.pitch_ref_rad), std::cos(0.3), 1e-12);
  // The acceleration points where the unlimited one did.
  const double ax = 4.0 * 10.0 + 1.0 * (0.25 + 10.0e-3);
  const double ay = 4.0 * 5.0 + 1.0 * (-0.5 + 5.0e-3);
  EXPECT_NEAR(o.ax_m_s2 * ay - o.ay_m_s2 * ax, 0.0, 1e-9);
  EXPECT_NEAR(std::hypot(o.ax_m_s2, o.ay_m_s2), g * std::tan(0.3), 1e-12);
  EXPECT_EQ(m.integral_x_m_s, 0.25);  // frozen while clipped
  EXPECT_EQ(m.integral_y_m_s, -0.5);
  // Inside the limit the integral runs, clamped at integral_limit / ki.
  p.gains.integral_limit = 0.1;
  const PositionLoopCoefficients<double> bounded = position_loop_coefficients(p, g);
  PositionLoopMemory<double> n{0.099, 0.0};
  (void)position_law(bounded, n, PositionSignals<double>{0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, 1.0);
  EXPECT_EQ(n.integral_x_m_s, 0.1);
}

}  // namespace
}  // namespace quadforce
