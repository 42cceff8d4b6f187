// The PID of eq. (3), (5), (6) on scripted input sequences with exact expected outputs.
#include <gtest/gtest.h>

#include <limits>

#include "quadforce/model/math.hpp"
#include "quadforce/control/pid.hpp"

namespace quadforce {
namespace {

constexpr double kDt = 0.01;

TEST(Pid, ProportionalAndIntegralOnAConstantError) {
  Pid pid(PidGains{2.0, 0.5, 0.0}, DerivativeSource::kError, false);
  // e = 1 every period: integral after n updates = n dt (rectangle rule including the current e).
  for (int n = 1; n <= 10; ++n) {
    EXPECT_NEAR(pid.update(1.0, 0.0, 0.0, kDt), 2.0 + 0.5 * n * kDt, 1e-15);
  }
}

TEST(Pid, DerivativeOnErrorKicksForOnePeriodAtAReferenceStep) {
  Pid pid(PidGains{0.0, 0.0, 3.0}, DerivativeSource::kError, false);
  EXPECT_EQ(pid.update(1.0, 0.0, 0.0, kDt), 0.0);  // first update: no reference history, no kick
  EXPECT_EQ(pid.update(1.0, 0.0, 0.0, kDt), 0.0);
  EXPECT_NEAR(pid.update(1.5, 0.0, 0.0, kDt), 3.0 * 0.5 / kDt, 1e-9);  // kd * dr / dt
  EXPECT_EQ(pid.update(1.5, 0.0, 0.0, kDt), 0.0);
  // The measured rate enters with a minus sign: e_dot = r_dot - y_dot.
  EXPECT_NEAR(pid.update(1.5, 0.0, 0.2, kDt), -0.6, 1e-15);
}

TEST(Pid, DerivativeOnMeasurementIgnoresReferenceSteps) {
  Pid pid(PidGains{0.0, 0.0, 3.0}, DerivativeSource::kMeasurement, false);
  pid.update(1.0, 0.0, 0.0, kDt);
  EXPECT_EQ(pid.update(2.0, 0.0, 0.0, kDt), 0.0);
  EXPECT_NEAR(pid.update(2.0, 0.0, 0.2, kDt), -0.6, 1e-15);
}

TEST(Pid, IntegralIsClampedByTheAntiWindupLimit) {
  PidGains g{0.0, 2.0, 0.0};
  g.integral_limit = 0.1;  // |ki * integral| <= 0.1
  Pid pid(g, DerivativeSource::kError, false);
  double u = 0.0;
  for (int i = 0; i < 1000; ++i) u = pid.update(1.0, 0.0, 0.0, kDt);
  EXPECT_NEAR(u, 0.1, 1e-15);
  // Unwinding starts at once when the error changes sign.
  EXPECT_NEAR(pid.update(-1.0, 0.0, 0.0, kDt), 0.1 - 2.0 * kDt, 1e-15);
}

TEST(Pid, ResetForgetsTheIntegralAndTheReferenceHistory) {
  Pid pid(PidGains{0.0, 1.0, 1.0}, DerivativeSource::kError, false);
  pid.update(1.0, 0.0, 0.0, kDt);
  pid.update(1.0, 0.0, 0.0, kDt);
  pid.reset();
  EXPECT_EQ(pid.integral(), 0.0);
  EXPECT_NEAR(pid.update(5.0, 0.0, 0.0, kDt), 5.0 * kDt, 1e-15);  // no kick from 1 -> 5
}

TEST(Pid, AngleErrorTakesTheShortWayRound) {
  Pid pid(PidGains{1.0, 0.0, 0.0}, DerivativeSource::kError, true);
  // Reference 3.1 rad, measured -3.1 rad: 0.083 rad apart through +-pi, not 6.2 rad.
  EXPECT_NEAR(pid.update(3.1, -3.1, 0.0, kDt), 6.2 - 2.0 * kPi, 1e-12);
}

}  // namespace
}  // namespace quadforce
