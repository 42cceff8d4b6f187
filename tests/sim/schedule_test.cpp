#include <gtest/gtest.h>

#include <limits>
#include <optional>
#include <vector>

#include "quadforce/sim/references.hpp"
#include "quadforce/sim/schedule.hpp"

namespace quadforce {
namespace {

TEST(Schedule, StepsAndRamps) {
  const Schedule s(4.98, {{10.0, 5.0, 0.0}, {20.0, 1.0, 10.0}});
  EXPECT_EQ(s(0.0), 4.98);
  EXPECT_EQ(s(9.999), 4.98);
  EXPECT_EQ(s(10.0), 5.0);  // a step takes effect at its time
  EXPECT_EQ(s(20.0), 5.0);
  EXPECT_DOUBLE_EQ(s(25.0), 3.0);  // halfway down the ramp
  EXPECT_EQ(s(30.0), 1.0);
  EXPECT_EQ(s(1e6), 1.0);
}

TEST(Schedule, ConstantWithoutChanges) {
  const Schedule s(2.5);
  EXPECT_EQ(s(-1.0), 2.5);
  EXPECT_EQ(s(100.0), 2.5);
}

TEST(Schedule, AtWithAHintGivesOperatorsValueForwardAndBack) {
  // Steps, ramps, a ramp right after a step and a step at a ramp's end.
  const Schedule s(4.98, {{1.0, 5.0, 0.0}, {2.0, 1.0, 3.0}, {5.0, 2.0, 0.0}, {7.0, -1.0, 0.5}});
  std::size_t passed = 0;
  // Forward at a control period that lands on every change time, then backwards and forwards
  // again: the hint must never give a value operator() does not.
  std::vector<double> times;
  for (int k = 0; k <= 9000; ++k) times.push_back(1e-3 * k);
  for (int k = 9000; k >= 0; k -= 7) times.push_back(1e-3 * k);
  for (double t : {6.9, 0.5, 7.25, 2.0, 1.999, 100.0, -1.0}) times.push_back(t);
  for (double t : times) {
    ASSERT_EQ(s.at(t, passed), s(t)) << "t = " << t;
    ASSERT_LE(passed, s.changes().size());
  }
  // In time order the search starts after the passed changes: all four once t > 7.5 s.
  passed = 0;
  EXPECT_EQ(s.at(8.0, passed), -1.0);
  EXPECT_EQ(passed, 4u);
}

TEST(Schedule, HeldUntilEndsAtTheNextChangeOrAtOnceInARamp) {
  const Schedule s(4.98, {{1.0, 5.0, 0.0}, {2.0, 1.0, 3.0}});
  std::size_t passed = 0;
  s.at(0.5, passed);
  EXPECT_EQ(s.held_until(0.5, passed), 1.0);
  s.at(1.0, passed);  // the step has happened: held until the ramp starts
  EXPECT_EQ(s.held_until(1.0, passed), 2.0);
  s.at(3.0, passed);  // in the ramp
  EXPECT_EQ(s.held_until(3.0, passed), 3.0);
  s.at(5.0, passed);  // after the last change
  EXPECT_EQ(s.held_until(5.0, passed), std::numeric_limits<double>::infinity());
}

TEST(ReferenceTracker, CachedReferencesEqualTheSchedulesForwardAndBack) {
  // Each schedule changes at its own times, so that the stretch over which all of them hold
  // ends at the earliest; ramps overlap, start and end while others hold, and z steps in the
  // middle of the yaw ramp.
  References r;
  r.z_m = Schedule(4.98, {{1.0, 5.0, 0.0}, {2.7, 5.005, 0.0}, {4.0, 5.01, 0.0}});
  r.roll_rad = Schedule(0.0, {{2.5, 0.1, 0.5}});
  r.pitch_rad = Schedule(0.0, {{3.0, -0.1, 0.0}});
  r.yaw_rad = Schedule(0.0, {{2.0, 1.5, 1.0}, {6.0, 0.0, 0.0}});
  r.force_N = Schedule(5.0, {{5.0, 7.0, 0.25}});
  ReferenceTracker tracker(r);
  tracker.reset();
  std::vector<double> times;
  for (int k = 0; k <= 8000; ++k) times.push_back(1e-3 * k);
  for (int k = 8000; k >= 0; k -= 13) times.push_back(1e-3 * k);
  for (double t : {2.75, 0.5, 5.1, 3.0, 2.999, 100.0, -1.0, 1.0}) times.push_back(t);
  for (double t : times) {
    const ReferencesAt& at = tracker.at(t);
    const ReferencesAt expected = scheduled_reference(r, t);
    ASSERT_EQ(at.z_m, expected.z_m) << "t = " << t;
    ASSERT_EQ(at.roll_rad, expected.roll_rad) << "t = " << t;
    ASSERT_EQ(at.pitch_rad, expected.pitch_rad) << "t = " << t;
    ASSERT_EQ(at.yaw_rad, expected.yaw_rad) << "t = " << t;
    ASSERT_EQ(at.force_N, r.force_N(t)) << "t = " << t;
  }
}

TEST(ReferenceTracker, ACopyMadeInARampGoesOnByItself) {
  References r;
  r.yaw_rad = Schedule(0.0, {{1.0, 1.5, 2.0}});
  r.force_N = Schedule(5.0, {{1.5, 7.0, 1.0}});
  std::optional<ReferenceTracker> original(std::in_place, r);
  original->reset();
  for (int k = 0; k <= 1600; ++k) original->at(1e-3 * k);  // both ramps under way
  ReferenceTracker copy = *original;
  original.reset();
  for (int k = 1601; k <= 4000; ++k) {
    const double t = 1e-3 * k;
    const ReferencesAt& at = copy.at(t);
    ASSERT_EQ(at.yaw_rad, r.yaw_rad(t)) << "t = " << t;
    ASSERT_EQ(at.force_N, r.force_N(t)) << "t = " << t;
  }
}

TEST(Schedule, RejectsOverlapsAndNegativeRamps) {
  EXPECT_THROW(Schedule(0.0, {{10.0, 1.0, 5.0}, {12.0, 2.0, 0.0}}), std::invalid_argument);
  EXPECT_THROW(Schedule(0.0, {{10.0, 1.0, 0.0}, {5.0, 2.0, 0.0}}), std::invalid_argument);
  EXPECT_THROW(Schedule(0.0, {{10.0, 1.0, -1.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace quadforce
