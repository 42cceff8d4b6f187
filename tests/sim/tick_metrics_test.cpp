// The tick metrics (episode::kTickMetrics) on ticks given by hand: each reduction against its
// value worked out on paper, one episode and four in lanes, and their place in metric_fields.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "quadforce/lanes/lanes4.hpp"
#include "quadforce/sim/metrics.hpp"

namespace quadforce {
namespace {

/// One tick of one episode, in the quantities a metric may read.
struct Tick {
  double z_m;
  double penetration_m;
  double qx;  ///< q_WB = (qx, 0, 0, w): a roll, cos(tilt) = 1 - 2 qx^2
  double yaw_ref_rad, yaw_rad;
};

/// The every-tick part after `ticks`, built as the engine's observer builds its views.
template <class L>
episode::LaneMetrics<L> fold(const std::vector<std::array<Tick, kLanesOf<L>>>& ticks) {
  episode::LaneMetrics<L> h;
  for (std::size_t n = 0; n < ticks.size(); ++n) {
    L x[13]{};
    ContactWrench<L> contact{};
    EulerAngles<L> euler{};
    L t{}, z_ref{}, yaw_ref{}, f_d{};
    Mask<L> saturated{};
    for (std::size_t i = 0; i < kLanesOf<L>; ++i) {
      const Tick& k = ticks[n][i];
      set_lane(t, i, 0.001 * double(n));
      set_lane(x[2], i, k.z_m);
      set_lane(x[6], i, k.qx);
      set_lane(x[9], i, std::sqrt(1.0 - k.qx * k.qx));
      set_lane(contact.penetration_m, i, k.penetration_m);
      set_lane(euler.yaw_rad, i, k.yaw_rad);
      set_lane(yaw_ref, i, k.yaw_ref_rad);
    }
    h.add(episode::TickView<L>{t, x, contact, euler, z_ref, yaw_ref, f_d, saturated});
  }
  return h;
}

RunSummary finish(const episode::LaneMetrics<double>& h, long long ticks) {
  const episode::MetricsAccumulator a(MetricsParams{}, 10.0, 0.001);
  return a.finish(ticks - 1, true, h);  // a completed run observes its steps + 1 ticks
}

// Three ticks: z 1, 3, 2 m; penetration -1 (apart), 0.5, 0.2 mm; roll from q_x 0, 0.3, 0.1;
// yaw errors 0.3, -0.4 and 2 pi - 0.1 (a full turn away: -0.1 once wrapped).
const std::vector<std::array<Tick, 1>> kThree = {{Tick{1.0, -1e-3, 0.0, 0.3, 0.0}},
                                                 {Tick{3.0, 0.5e-3, 0.3, 0.0, 0.4}},
                                                 {Tick{2.0, 0.2e-3, 0.1, 2.0 * kPi, 0.1}}};

TEST(TickMetrics, EachReductionGivesItsValueByHand) {
  const RunSummary r = finish(fold<double>(kThree), 3);
  EXPECT_EQ(r.final_z_m, 2.0);                   // the last tick's
  EXPECT_EQ(r.max_penetration_m, 0.5e-3);        // the largest
  EXPECT_NEAR(r.max_tilt_rad, std::acos(1.0 - 2.0 * 0.09), 1e-15);  // q_x = 0.3's
  EXPECT_NEAR(r.yaw_rmse_rad, std::sqrt((0.09 + 0.16 + 0.01) / 3.0), 1e-15);
}

TEST(TickMetrics, MaxPenetrationStartsAtZeroAndTiltAtLevel) {
  // Never in contact and never tilted: 0 m and 0 rad, not the penetration of the run.
  const std::vector<std::array<Tick, 1>> apart = {{Tick{1.0, -0.2, 0.0, 0.0, 0.0}},
                                                  {Tick{1.0, -0.1, 0.0, 0.0, 0.0}}};
  const RunSummary r = finish(fold<double>(apart), 2);
  EXPECT_EQ(r.max_penetration_m, 0.0);
  EXPECT_EQ(r.max_tilt_rad, 0.0);
  EXPECT_EQ(r.yaw_rmse_rad, 0.0);
}

TEST(TickMetrics, EachLaneGetsTheBitsOfItsEpisodeAlone) {
  // Four episodes side by side: lane i's ticks are kThree's, scaled and shifted per lane.
  std::vector<std::array<Tick, 4>> lanes(kThree.size());
  std::array<std::vector<std::array<Tick, 1>>, 4> alone;
  for (std::size_t i = 0; i < 4; ++i) {
    for (std::size_t n = 0; n < kThree.size(); ++n) {
      Tick k = kThree[n][0];
      k.z_m += double(i) * 0.7;
      k.penetration_m *= double(i + 1);
      k.qx *= 1.0 - 0.2 * double(i);
      k.yaw_rad -= 0.05 * double(i * n);
      lanes[n][i] = k;
      alone[i].push_back({k});
    }
  }
  const episode::LaneMetrics<Lanes4> h = fold<Lanes4>(lanes);
  for (std::size_t i = 0; i < 4; ++i) {
    const RunSummary in_lanes = finish(h.lane(i), 3);
    const RunSummary by_itself = finish(fold<double>(alone[i]), 3);
    EXPECT_EQ(in_lanes.final_z_m, by_itself.final_z_m) << "lane " << i;
    EXPECT_EQ(in_lanes.max_penetration_m, by_itself.max_penetration_m) << "lane " << i;
    EXPECT_EQ(in_lanes.max_tilt_rad, by_itself.max_tilt_rad) << "lane " << i;
    EXPECT_EQ(in_lanes.yaw_rmse_rad, by_itself.yaw_rmse_rad) << "lane " << i;
  }
}

TEST(TickMetrics, TheirFieldsComeAfterFinalForceInTheMetricList) {
  std::vector<std::string> names;
  for (const MetricField& f : metric_fields()) names.push_back(f.name);
  const auto first = std::find(names.begin(), names.end(), "final_force_N");
  ASSERT_LT(first + 6, names.end());
  EXPECT_EQ(std::vector<std::string>(first, first + 6),
            (std::vector<std::string>{"final_force_N", "final_z_m", "max_penetration_m",
                                      "max_tilt_rad", "yaw_rmse_rad", "tool_lateral_drift_m"}));
  EXPECT_EQ(std::vector<std::string>(names.end() - 2, names.end()),
            (std::vector<std::string>{"steps", "diverged_time_s"}));
  RunSummary r;
  r.max_tilt_rad = 0.25;
  for (const MetricField& f : metric_fields()) {
    if (std::string(f.name) == "max_tilt_rad") {
      EXPECT_EQ(f.value(r), 0.25);
    }
  }
}

}  // namespace
}  // namespace quadforce
