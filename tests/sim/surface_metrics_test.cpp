// The metrics of the tool along its surface (tool_lateral_drift_m, slip_time_s, the drifted
// status) and the further planes' peaks, on ticks given by hand: each against its value worked
// out on paper, for a ceiling, a wall and an offset tool, one episode and four in lanes.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "quadforce/lanes/lanes4.hpp"
#include "quadforce/sim/metrics.hpp"

namespace quadforce {
namespace {

/// One tick of one episode: the centre's position and velocity, a yaw (q_WB about z_W), a yaw
/// rate, the surface's normal force and the first plane's.
struct Tick {
  double p[3];
  double v[3];
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
  double f_N = 0.0;
  double plane_f_N = 0.0;
  double plane_depth_m = -1.0;
};

/// What the scenario sets per lane (start_lane_metrics): the surface's g, the tool offset,
/// metrics.slip_speed, whether there are planes.
struct LaneSetup {
  double g[3] = {0.0, 0.0, 1.0};  // the paper's ceiling
  double tool_B_m[3] = {0.0, 0.0, 0.0};
  double slip_speed_m_s = 0.001;
  bool planes = false;
};

template <class L>
episode::LaneMetrics<L> fold(const std::vector<std::array<Tick, kLanesOf<L>>>& ticks,
                             const std::array<LaneSetup, kLanesOf<L>>& setup) {
  episode::LaneMetrics<L> h;
  for (std::size_t i = 0; i < kLanesOf<L>; ++i) {
    episode::LaneMetrics<double> one;
    const LaneSetup& s = setup[i];
    for (int j = 0; j < 3; ++j) {
      one.into_surface_W[j] = s.g[j];
      one.tool_B_m[j] = s.tool_B_m[j];
    }
    one.tool_offset = s.tool_B_m[0] != 0.0 || s.tool_B_m[1] != 0.0 || s.tool_B_m[2] != 0.0;
    one.tilted_surface = s.g[0] != 0.0 || s.g[1] != 0.0;
    one.has_planes = s.planes;
    one.slip_speed_sq = s.slip_speed_m_s * s.slip_speed_m_s;
    h.set_lane_to(i, one);
  }
  for (std::size_t n = 0; n < ticks.size(); ++n) {
    L x[13]{};
    ContactWrench<L> contact{};
    EulerAngles<L> euler{};
    L t{}, z_ref{}, yaw_ref{}, f_d{};
    Mask<L> saturated{};
    for (std::size_t i = 0; i < kLanesOf<L>; ++i) {
      const Tick& k = ticks[n][i];
      set_lane(t, i, 0.001 * double(n));
      for (int j = 0; j < 3; ++j) {
        set_lane(x[j], i, k.p[j]);
        set_lane(x[3 + j], i, k.v[j]);
      }
      set_lane(x[8], i, std::sin(0.5 * k.yaw_rad));  // q = (0, 0, sin, cos) of half the yaw
      set_lane(x[9], i, std::cos(0.5 * k.yaw_rad));
      set_lane(x[12], i, k.yaw_rate_rad_s);
      set_lane(contact.normal_force_N, i, k.f_N);
      set_lane(contact.planes_normal_force_N[0], i, k.plane_f_N);
      set_lane(contact.planes_penetration_m[0], i, k.plane_depth_m);
      set_lane(f_d, i, 5.0);
    }
    h.add(episode::TickView<L>{t, x, contact, euler, z_ref, yaw_ref, f_d, saturated});
  }
  return h;
}

RunSummary finish(const episode::LaneMetrics<double>& h, long long ticks, std::size_t planes = 0,
                  double drift_limit_m = 0.01) {
  MetricsParams p;
  p.drift_limit_m = drift_limit_m;
  const episode::MetricsAccumulator a(p, 10.0, 0.001, planes);
  return a.finish(ticks - 1, true, h);
}

RunSummary one(const std::vector<Tick>& ticks, const LaneSetup& setup = {}, std::size_t planes = 0,
               double drift_limit_m = 0.01) {
  std::vector<std::array<Tick, 1>> v;
  for (const Tick& k : ticks) v.push_back({k});
  return finish(fold<double>(v, {setup}), static_cast<long long>(ticks.size()), planes,
                drift_limit_m);
}

TEST(SurfaceMetrics, ACeilingMeasuresTheDriftInTheHorizontalPlaneFromFirstContact) {
  // Apart at (1, 1) (not counted), first contact at (0.2, 0, 5), then 3-4-5 mm away and 2 mm
  // down (along the normal: not counted), then back. The largest: 5 mm. Slip: 2 mm/s along x
  // at the second contact tick (above 1 mm/s), 0.5 mm/s and 3 mm/s along z (not along) else.
  const std::vector<Tick> ticks = {
      {{1.0, 1.0, 4.0}, {0.0, 0.0, 0.0}, 0.0, 0.0, 0.0},
      {{0.2, 0.0, 5.0}, {0.0, 0.0, 0.003}, 0.0, 0.0, 1.0},
      {{0.203, 0.004, 4.998}, {0.002, 0.0, 0.0}, 0.0, 0.0, 2.0},
      {{0.201, 0.0, 5.0}, {0.0005, 0.0, 0.0}, 0.0, 0.0, 3.0},
  };
  const RunSummary r = one(ticks);
  ASSERT_TRUE(r.tool_lateral_drift_m);
  EXPECT_NEAR(*r.tool_lateral_drift_m, 0.005, 1e-15);
  EXPECT_NEAR(r.slip_time_s, 0.001, 1e-18);  // one tick of physics_dt
  EXPECT_EQ(r.status, EpisodeStatus::kOk);   // 5 mm < 10 mm
  // The drift limit below it: drifted.
  EXPECT_EQ(one(ticks, {}, 0, 0.004).status, EpisodeStatus::kDrifted);
}

TEST(SurfaceMetrics, WithoutContactTheDriftIsNullAndNothingSlips) {
  const RunSummary r = one({{{0.0, 0.0, 1.0}, {5.0, 0.0, 0.0}}, {{9.0, 0.0, 1.0}, {5.0, 0.0, 0.0}}});
  EXPECT_FALSE(r.tool_lateral_drift_m);
  EXPECT_EQ(r.slip_time_s, 0.0);
}

TEST(SurfaceMetrics, AWallCountsOnlyTheMotionAlongIt) {
  // A wall x = 1 pressed from x < 1 (g = +x): 7 mm into it is no drift, 3 mm along y and 4 mm
  // along z are 5 mm. A velocity of 10 mm/s into the wall is no slip; 0.54 + 0.72 mm/s along
  // it is 0.9 mm/s, below the 1 mm/s slip speed; 1.2 and 1.6 is 2 mm/s.
  LaneSetup wall;
  wall.g[0] = 1.0;
  wall.g[2] = 0.0;
  const std::vector<Tick> ticks = {
      {{1.0, 0.0, 2.0}, {0.01, 0.0, 0.0}, 0.0, 0.0, 1.0},
      {{1.007, 0.003, 2.004}, {0.0, 0.00054, 0.00072}, 0.0, 0.0, 1.0},
      {{1.0, 0.0, 2.0}, {0.0, 0.0012, 0.0016}, 0.0, 0.0, 1.0},
  };
  const RunSummary r = one(ticks, wall);
  ASSERT_TRUE(r.tool_lateral_drift_m);
  EXPECT_NEAR(*r.tool_lateral_drift_m, 0.005, 1e-15);
  EXPECT_NEAR(r.slip_time_s, 0.001, 1e-18);
}

TEST(SurfaceMetrics, AnOffsetToolIsMeasuredAtTheToolNotTheCentre) {
  // The tool 0.1 m ahead (body x) on a ceiling. The centre stays at the origin and yaws by a
  // quarter turn at 0.5 rad/s: the tool point moves from (0.1, 0, 0) to (0, 0.1, 0), 0.1414 m,
  // at 0.05 m/s along the surface (omega x r), all ticks slipping; the centre never moves.
  LaneSetup tool;
  tool.tool_B_m[0] = 0.1;
  const std::vector<Tick> ticks = {
      {{0.0, 0.0, 5.0}, {0.0, 0.0, 0.0}, 0.0, 0.5, 1.0},
      {{0.0, 0.0, 5.0}, {0.0, 0.0, 0.0}, kPi / 4.0, 0.5, 1.0},
      {{0.0, 0.0, 5.0}, {0.0, 0.0, 0.0}, kPi / 2.0, 0.5, 1.0},
  };
  const RunSummary r = one(ticks, tool);
  ASSERT_TRUE(r.tool_lateral_drift_m);
  EXPECT_NEAR(*r.tool_lateral_drift_m, 0.1 * std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(r.slip_time_s, 0.003, 1e-18);
  EXPECT_EQ(r.status, EpisodeStatus::kDrifted);
  // The same with the tool at the centre: nothing moves.
  const RunSummary centre = one(ticks);
  EXPECT_EQ(*centre.tool_lateral_drift_m, 0.0);
  EXPECT_EQ(centre.slip_time_s, 0.0);
}

TEST(SurfaceMetrics, APlaneGetsItsPeakForceAndPenetrationAndAnAbsentOneNull) {
  LaneSetup ground;
  ground.planes = true;
  const std::vector<Tick> ticks = {
      {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, 0.0, 0.0, 0.0, 9.81, 0.000981},
      {{0.0, 0.0, 0.1}, {0.0, 0.0, 0.0}, 0.0, 0.0, 0.0, 12.5, 0.00125},
      {{0.0, 0.0, 0.2}, {0.0, 0.0, 0.0}, 0.0, 0.0, 0.0, 0.0, -0.2},
  };
  const RunSummary r = one(ticks, ground, 1);
  ASSERT_TRUE(r.plane_peak_force_N[0]);
  EXPECT_EQ(*r.plane_peak_force_N[0], 12.5);
  EXPECT_EQ(*r.plane_max_penetration_m[0], 0.00125);
  EXPECT_FALSE(r.plane_peak_force_N[1]);
  EXPECT_FALSE(r.plane_max_penetration_m[2]);
  // Without planes every one is null.
  EXPECT_FALSE(one(ticks).plane_peak_force_N[0]);
}

TEST(SurfaceMetrics, EachLaneGetsTheBitsOfItsEpisodeAlone) {
  // Four episodes: a ceiling, a wall, an offset tool, a ground; lane i's ticks shifted per lane.
  std::array<LaneSetup, 4> setup;
  setup[1].g[0] = 1.0;
  setup[1].g[2] = 0.0;
  setup[2].tool_B_m[0] = 0.05;
  setup[2].tool_B_m[2] = 0.1;
  setup[3].planes = true;
  std::vector<std::array<Tick, 4>> lanes;
  for (std::size_t n = 0; n < 20; ++n) {
    std::array<Tick, 4> row;
    for (std::size_t i = 0; i < 4; ++i) {
      const double s = 0.001 * double(n) * double(i + 1);
      row[i] = Tick{{s, 0.5 * s, 5.0 - s}, {s, -s, 0.3 * s}, 0.1 * s, s,
                    n % 7 == 3 ? 0.0 : 1.0 + s, 9.0 * s, s - 0.01};
    }
    lanes.push_back(row);
  }
  const episode::LaneMetrics<Lanes4> h = fold<Lanes4>(lanes, setup);
  for (std::size_t i = 0; i < 4; ++i) {
    std::vector<std::array<Tick, 1>> alone;
    for (const auto& row : lanes) alone.push_back({row[i]});
    const RunSummary in_lanes = finish(h.lane(i), 20, 1);
    const RunSummary by_itself = finish(fold<double>(alone, {setup[i]}), 20, 1);
    EXPECT_EQ(in_lanes.tool_lateral_drift_m, by_itself.tool_lateral_drift_m) << "lane " << i;
    EXPECT_EQ(in_lanes.slip_time_s, by_itself.slip_time_s) << "lane " << i;
    EXPECT_EQ(in_lanes.plane_peak_force_N[0], by_itself.plane_peak_force_N[0]) << "lane " << i;
    EXPECT_EQ(in_lanes.plane_max_penetration_m[0], by_itself.plane_max_penetration_m[0])
        << "lane " << i;
    EXPECT_EQ(in_lanes.status, by_itself.status) << "lane " << i;
  }
}

}  // namespace
}  // namespace quadforce
