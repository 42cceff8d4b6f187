// Angle conventions: Euler angles, their rates, wrapping.
#include <gtest/gtest.h>

#include <cmath>

#include "quadforce/model/math.hpp"

namespace quadforce {
namespace {

TEST(EulerRates, MatchTheFiniteDifferenceOfTheAnglesUnderAConstantBodyRate) {
  const EulerZYX start{0.3, -0.4, 2.0};
  const Vec3 w_B(0.7, -1.1, 0.5);
  const Quat q0 = quaternion_from_euler(start);
  const Vec3 rates = euler_rates_from_body_rates(q0.toRotationMatrix(), w_B);
  // q(h) = q0 exp(w h / 2) exactly for a constant body rate; central difference of the angles.
  const double h = 1e-6;
  const auto angles_at = [&](double t) {
    const Quat q = q0 * Quat(Eigen::AngleAxisd(w_B.norm() * t, w_B.normalized()));
    return euler_from_rotation(q.toRotationMatrix());
  };
  const EulerZYX plus = angles_at(h);
  const EulerZYX minus = angles_at(-h);
  // Central differences: O(h^2) truncation, ~1e-10 rounding for h = 1e-6.
  EXPECT_NEAR(rates.x(), (plus.roll_rad - minus.roll_rad) / (2 * h), 1e-8);
  EXPECT_NEAR(rates.y(), (plus.pitch_rad - minus.pitch_rad) / (2 * h), 1e-8);
  EXPECT_NEAR(rates.z(), (plus.yaw_rad - minus.yaw_rad) / (2 * h), 1e-8);
}

TEST(EulerAngles, RoundTripThroughTheQuaternion) {
  const EulerZYX e{-0.5, 0.25, -3.0};
  const EulerZYX back = euler_from_rotation(quaternion_from_euler(e).toRotationMatrix());
  EXPECT_NEAR(back.roll_rad, e.roll_rad, 1e-14);
  EXPECT_NEAR(back.pitch_rad, e.pitch_rad, 1e-14);
  EXPECT_NEAR(back.yaw_rad, e.yaw_rad, 1e-14);
}

TEST(WrapAngle, MapsIntoTheHalfOpenInterval) {
  EXPECT_EQ(wrap_angle(0.5), 0.5);
  EXPECT_NEAR(wrap_angle(3.0 * kPi / 2.0), -kPi / 2.0, 1e-15);
  EXPECT_NEAR(wrap_angle(-3.0 * kPi / 2.0), kPi / 2.0, 1e-15);
  EXPECT_NEAR(wrap_angle(kPi), -kPi, 1e-15);
  EXPECT_NEAR(wrap_angle(20.0 * kPi + 0.1), 0.1, 1e-13);
}

}  // namespace
}  // namespace quadforce
