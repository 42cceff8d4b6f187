// The outer force loop: signs of eq. (9)-(13), the engagement rules, eq. (8), the bounds.
#include <gtest/gtest.h>

#include "quadforce/control/force_controller.hpp"

namespace quadforce {
namespace {

constexpr double kDt = 0.001;

ForceControlParams params(ForceControlMode mode, EngageMode engage = EngageMode::kAlways) {
  ForceControlParams p;
  p.mode = mode;
  p.filter = AdmittanceParams{1.0, 400.0, 1.0};
  p.engage = engage;
  return p;
}

TEST(ForceController, NoneTracksTheScheduleUntouched) {
  ForceController f(params(ForceControlMode::kNone), kDt);
  const ForceControlOutput out = f.update(0.0, 4.98, 30.0, 5.0);
  EXPECT_EQ(out.z_cmd_m, 4.98);
  EXPECT_EQ(out.z_c_m, 0.0);
  EXPECT_FALSE(out.engaged);
}

TEST(ForceController, ForceErrorRaisesTheReferenceWhileTheForceIsTooSmall) {
  ForceController f(params(ForceControlMode::kForceError), kDt);
  ForceControlOutput out;
  for (int i = 0; i < 100; ++i) out = f.update(i * kDt, 5.0, 1.0, 5.0);  // f_e < f_d
  EXPECT_GT(out.z_c_m, 0.0);
  EXPECT_DOUBLE_EQ(out.z_cmd_m, 5.0 + out.z_c_m);  // eq. (12)
  ForceController g(params(ForceControlMode::kForceError), kDt);
  for (int i = 0; i < 100; ++i) out = g.update(i * kDt, 5.0, 9.0, 5.0);  // f_e > f_d
  EXPECT_LT(out.z_c_m, 0.0);
}

TEST(ForceController, ForceErrorSteadyStateIsTheFilterDcGain) {
  // Held error e_f = f_e - f_d = -2 N: z_c -> 2 N / k. The slow pole of s^2+400s+1 is
  // -1/400 s^-1, so 40 000 s is 100 time constants.
  ForceControlParams p = params(ForceControlMode::kForceError);
  ForceController f(p, 1.0);  // a coarse period is exact too (ZOH)
  ForceControlOutput out;
  for (int i = 0; i < 40000; ++i) out = f.update(i * 1.0, 5.0, 3.0, 5.0);
  EXPECT_NEAR(out.z_c_m, 2.0, 1e-9);
}

TEST(ForceController, LiteralEpsilonSignLowersTheReferenceWhenTheForceIsTooSmall) {
  ForceControlParams p = params(ForceControlMode::kForceError);
  p.correction_sign = CorrectionSign::kLiteralEpsilon;
  ForceController f(p, kDt);
  ForceControlOutput out;
  for (int i = 0; i < 100; ++i) out = f.update(i * kDt, 5.0, 1.0, 5.0);  // f_e < f_d
  EXPECT_LT(out.z_c_m, 0.0);  // away from the ceiling: this reading cannot build up force
}

TEST(ForceController, ForceModeYieldsToThePush) {
  ForceController f(params(ForceControlMode::kForce), kDt);
  ForceControlOutput out;
  for (int i = 0; i < 100; ++i) out = f.update(i * kDt, 5.0, 10.0, 0.0);
  EXPECT_LT(out.z_c_m, 0.0);  // a compressive force lowers the reference
}

TEST(ForceController, ImpedanceReferenceUsesEquationEight) {
  ForceControlParams p = params(ForceControlMode::kImpedanceReference);
  p.assumed_ceiling_height_m = 5.0;
  p.assumed_stiffness_N_per_m = 1000.0;
  p.filter.k = 100.0;
  ForceController f(p, kDt);
  const ForceControlOutput out = f.update(0.0, 4.98, 0.0, 5.0);
  const double k_eff = 100.0 * 1000.0 / 1100.0;
  EXPECT_DOUBLE_EQ(out.z_cmd_m, 5.0 + 5.0 / k_eff);  // no force yet: z_c = 0
}

TEST(ForceController, ImpedanceReferenceSettlesAtTheDesiredForceWhenTheModelIsRight) {
  // Static loop: perfect position tracking z = z_cmd against a spring k_e at z_e.
  ForceControlParams p = params(ForceControlMode::kImpedanceReference);
  p.filter = AdmittanceParams{1.0, 40.0, 100.0};
  ForceController f(p, 0.01);
  double force = 0.0;
  for (int i = 0; i < 5000; ++i) {
    const ForceControlOutput out = f.update(i * 0.01, 4.98, force, 5.0);
    force = std::max(0.0, 1000.0 * (out.z_cmd_m - 5.0));
  }
  EXPECT_NEAR(force, 5.0, 1e-6);
}

TEST(ForceController, OnContactEngagesAtTheFirstForceAboveTheThreshold) {
  ForceControlParams p = params(ForceControlMode::kForceError, EngageMode::kOnContact);
  p.engage_threshold_N = 0.5;
  ForceController f(p, kDt);
  EXPECT_FALSE(f.update(0.0, 5.0, 0.5, 5.0).engaged);
  EXPECT_EQ(f.update(0.001, 5.0, 0.0, 5.0).z_c_m, 0.0);
  EXPECT_TRUE(f.update(0.002, 5.0, 0.6, 5.0).engaged);
  EXPECT_TRUE(f.update(0.003, 5.0, 0.0, 5.0).engaged);  // latched
}

TEST(ForceController, AtTimeEngagesAtTheGivenTime) {
  ForceControlParams p = params(ForceControlMode::kForceError, EngageMode::kAtTime);
  p.engage_time_s = 10.0;
  ForceController f(p, kDt);
  EXPECT_FALSE(f.update(9.999, 5.0, 0.0, 5.0).engaged);
  EXPECT_TRUE(f.update(10.0, 5.0, 0.0, 5.0).engaged);
}

TEST(ForceController, CorrectionLimitsBoundTheOutput) {
  ForceControlParams p = params(ForceControlMode::kForceError);
  p.correction_max_m = 0.01;
  ForceController f(p, 0.01);
  ForceControlOutput out;
  for (int i = 0; i < 10000; ++i) out = f.update(i * 0.01, 5.0, 0.0, 5.0);
  EXPECT_EQ(out.z_c_m, 0.01);
  EXPECT_EQ(out.z_cmd_m, 5.01);
}

}  // namespace
}  // namespace quadforce
