// tick_plan and whole_ratio: counts of physics steps are checked before they become integers,
// and bounded (at most 10^10 steps, physics_dt in [1e-6, 1] s).
#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "quadforce/sim/scenario.hpp"

namespace quadforce {
namespace {

/// The message of the std::invalid_argument that tick_plan throws; empty if it throws nothing.
std::string refusal(const TimeSettings& time) {
  try {
    (void)tick_plan(time);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(TickPlan, CountsWithinTheLimitAreExact) {
  const TickPlan plan = tick_plan(TimeSettings{1e7, 0.001, 0.002, 0.01});
  EXPECT_EQ(plan.physics_steps, 10'000'000'000LL);  // exactly the limit
  EXPECT_EQ(plan.control_every, 2);
  EXPECT_EQ(plan.output_every, 10);
  EXPECT_EQ(whole_ratio(30.0, 0.001), 30000);
}

TEST(TickPlan, ACountPastTheLimitIsRefusedNotCast) {
  // 10^23 steps: round(ratio) cast to long long was undefined behaviour (it gave
  // -9223372036854775808 on x86-64, and the run never ended).
  const std::string huge = refusal(TimeSettings{1e20, 0.001, 0.001, 0.001});
  EXPECT_NE(huge.find("duration is more than 10000000000 physics steps"), std::string::npos)
      << huge;
  EXPECT_NE(refusal(TimeSettings{10'000'000.001, 0.001, 0.001, 0.001}), "");  // one step over
  EXPECT_NE(refusal(TimeSettings{1.0, 0.001, 1e300, 0.001}).find("control_dt"), std::string::npos);
  EXPECT_NE(refusal(TimeSettings{1.0, 0.001, 0.001, 1e300}).find("output.dt"), std::string::npos);
  // The ratio of a period and the step is 0 (no whole multiple) past the limit, never a cast.
  EXPECT_EQ(whole_ratio(1e20, 0.001), 0);
  EXPECT_EQ(whole_ratio(std::numeric_limits<double>::max(), 1e-300), 0);
  EXPECT_EQ(whole_ratio(std::numeric_limits<double>::quiet_NaN(), 1.0), 0);
}

TEST(TickPlan, DenormalAndAbsurdPhysicsStepsAreRefused) {
  for (const double dt : {5e-324, 1e-300, 1e-7, 2.0, 1e300}) {
    EXPECT_NE(refusal(TimeSettings{1.0, dt, dt, dt}).find("physics_dt must be in [1e-06, 1] s"),
              std::string::npos)
        << "physics_dt = " << dt << ": " << refusal(TimeSettings{1.0, dt, dt, dt});
  }
  EXPECT_EQ(refusal(TimeSettings{1.0, 1e-6, 1e-6, 1e-6}), "");
  EXPECT_EQ(refusal(TimeSettings{10.0, 1.0, 1.0, 1.0}), "");
}

}  // namespace
}  // namespace quadforce
