#include <gtest/gtest.h>

#include <vector>

#include "quadforce/core/schedule.hpp"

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

TEST(Schedule, RejectsOverlapsAndNegativeRamps) {
  EXPECT_THROW(Schedule(0.0, {{10.0, 1.0, 5.0}, {12.0, 2.0, 0.0}}), std::invalid_argument);
  EXPECT_THROW(Schedule(0.0, {{10.0, 1.0, 0.0}, {5.0, 2.0, 0.0}}), std::invalid_argument);
  EXPECT_THROW(Schedule(0.0, {{10.0, 1.0, -1.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace quadforce
