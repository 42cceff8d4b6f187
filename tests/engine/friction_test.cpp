// Coulomb friction with stiction at the tool (environment.surface.friction, model/surface.hpp)
// against its analytic cases: a vehicle pressed into a ceiling by a tilted thrust that also
// pushes it sideways. With equal rotor thrusts and the tool at the centre of gravity nothing
// turns it, so it is a point mass: pushed up into the ceiling with f_n = T cos(theta) - m g and
// sideways with F = T sin(theta). Below mu_s f_n it holds (the presliding spring yields F / k_t
// and then nothing moves); above it slides with a = (F - mu_k f_n) / m. And the lanes against
// the lone runs, bit for bit.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "quadforce/engine/episode_batch.hpp"
#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/scenario_yaml.hpp"

namespace quadforce {
namespace {

constexpr double kMass = 1.0, kG = 9.81, kNormal = 5.0;  // kg, m/s^2, N (on k_e = 1000 N/m)
constexpr double kMuStatic = 0.5, kMuKinetic = 0.4;

/// The thrust T (N) and pitch theta (rad) that press with kNormal and push along +x with F.
struct Push {
  double thrust_N, pitch_rad;
};
Push push_of(double lateral_N) {
  const double up = kNormal + kMass * kG;
  return {std::hypot(up, lateral_N), std::atan2(lateral_N, up)};
}

/// Pressed into a ceiling at 5 m at rest, at its equilibrium depth f_n / k_e, pitched by theta.
Scenario pressed(double pitch_rad, const std::vector<std::string>& sets = {}) {
  const io::ScenarioSource source{"friction test", R"(
name: friction
duration: 12.0
physics_dt: 0.001
control_dt: 0.001
vehicle: {mass: 1.0, arm_length: 0.25, inertia: [0.0128, 0.0128, 0.0232], yaw_moment_coefficient: 0.0383}
environment:
  surface:
    normal: [0.0, 0.0, -1.0]
    distance: 5.0
    stiffness: 1000.0
    damping: 20.0
    friction: {static: 0.5, kinetic: 0.4}
references:
  z: 5.0
initial:
  position: [0.0, 0.0, 5.005]
)", "friction"};
  char attitude[64];  // the pitch in full (std::to_string keeps 6 decimals)
  std::snprintf(attitude, sizeof attitude, "initial.attitude=[0, %.17g, 0]", pitch_rad);
  std::vector<std::string> all{attitude};
  all.insert(all.end(), sets.begin(), sets.end());
  return io::load_scenario(source, all);
}

/// x(t) and vx(t) of episodes driven by equal rotor thrusts T / 4, every control period.
struct Track {
  std::vector<double> t, x, vx, friction_x;
};
std::vector<Track> drive(const std::vector<Scenario>& scenarios, const std::vector<double>& thrust_N) {
  EpisodeBatch batch(scenarios, BatchAction::kRotorThrusts);
  std::vector<Track> tracks(scenarios.size());
  std::vector<double> actions(4 * scenarios.size());
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    for (std::size_t j = 0; j < 4; ++j) actions[4 * i + j] = thrust_N[i] / 4.0;
  }
  for (bool running = true; running;) {
    running = false;
    for (std::size_t i = 0; i < scenarios.size(); ++i) {
      const EpisodeSignals& s = batch.signals(i);
      const ControllerInput& truth = s.truth();
      tracks[i].t.push_back(truth.t_s);
      tracks[i].x.push_back(truth.p_W_m[0]);
      tracks[i].vx.push_back(truth.v_W_m_s[0]);
      tracks[i].friction_x.push_back(truth.force_W_N[0]);
      running = running || s.end == EpisodeEnd::kRunning;
    }
    if (running) batch.step(actions);
  }
  return tracks;
}

/// The sample of a track's signal v at time t (s): one sample per 1 ms control period.
double at(const std::vector<double>& v, double t) {
  return v[static_cast<std::size_t>(std::lround(t / 1e-3))];
}

TEST(Friction, BelowMuStaticTheToolHoldsWithoutCreep) {
  const double F = 0.98 * kMuStatic * kNormal;
  const Push p = push_of(F);
  const Track r = drive({pressed(p.pitch_rad)}, {p.thrust_N})[0];
  ASSERT_NEAR(r.t.back(), 12.0, 1e-9);
  // The presliding spring takes F at e = F / k_t = 0.245 mm, critically damped: settled in 1 s.
  EXPECT_NEAR(at(r.x, 1.0), F / 1.0e4, 1e-3 * F / 1.0e4);
  // Then nothing moves: creep over 10 s below 1 mm (the issue's bound), here below 1 nm.
  EXPECT_LT(std::abs(at(r.x, 11.0) - at(r.x, 1.0)), 1e-9);
  // The friction force holds the push: -F in x.
  EXPECT_NEAR(at(r.friction_x, 11.0), -F, 1e-9);
}

TEST(Friction, AboveMuStaticTheToolSlidesWithTheKineticForce) {
  const double F = 1.02 * kMuStatic * kNormal;
  const Push p = push_of(F);
  const Track r = drive({pressed(p.pitch_rad)}, {p.thrust_N})[0];
  const double expected = (F - kMuKinetic * kNormal) / kMass;  // 0.55 m/s^2
  const double measured = (at(r.vx, 6.0) - at(r.vx, 2.0)) / 4.0;
  EXPECT_NEAR(measured, expected, 0.02 * expected);
  EXPECT_NEAR(at(r.friction_x, 4.0), -kMuKinetic * kNormal, 1e-6 * kNormal);
  // x(t) over [2, 6] s is the parabola of that acceleration.
  const double dx = at(r.x, 6.0) - at(r.x, 2.0);
  EXPECT_NEAR(dx, at(r.vx, 2.0) * 4.0 + 0.5 * expected * 16.0, 0.02 * dx);
}

TEST(Friction, TheThresholdIsMuStaticInLanesAsAlone) {
  // 0.98 and 1.02 of mu_s f_n, 0.5 mu_s, and 0.98 mu_s f_n on a surface of twice the grip, in
  // four lanes: those above mu_s f_n slide, the others hold; each lane is its episode alone,
  // bit for bit.
  const std::vector<double> factors = {0.98, 1.02, 0.5, 0.98};
  std::vector<Scenario> scenarios;
  std::vector<double> thrust;
  for (std::size_t i = 0; i < factors.size(); ++i) {
    const Push p = push_of(factors[i] * kMuStatic * kNormal);
    scenarios.push_back(pressed(p.pitch_rad, i == 3 ? std::vector<std::string>{
                                                          "environment.surface.friction={static: 1.0, kinetic: 0.8}"}
                                                    : std::vector<std::string>{}));
    thrust.push_back(p.thrust_N);
  }
  const std::vector<Track> lanes = drive(scenarios, thrust);
  for (const std::size_t i : {0u, 2u, 3u}) {
    EXPECT_LT(std::abs(at(lanes[i].x, 11.0) - at(lanes[i].x, 1.0)), 1e-9) << "lane " << i;
  }
  EXPECT_GT(at(lanes[1].x, 11.0), 1.0);
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    const Track alone = drive({scenarios[i]}, {thrust[i]})[0];
    ASSERT_EQ(alone.x.size(), lanes[i].x.size());
    for (std::size_t k = 0; k < alone.x.size(); ++k) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(alone.x[k]), std::bit_cast<std::uint64_t>(lanes[i].x[k]))
          << "lane " << i << ", tick " << k;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(alone.friction_x[k]),
                std::bit_cast<std::uint64_t>(lanes[i].friction_x[k]))
          << "lane " << i << ", tick " << k;
    }
  }
}

TEST(Friction, WithoutItTheSamePushSlidesFreely) {
  // The same surface without friction (the ceiling's own branch): a = F / m from the start.
  const double F = 0.5 * kMuStatic * kNormal;
  const Push p = push_of(F);
  const Track r = drive({pressed(p.pitch_rad, {"environment.surface.friction={static: 0, kinetic: 0}"})},
                        {p.thrust_N})[0];
  EXPECT_NEAR(at(r.vx, 4.0) / 4.0, F / kMass, 1e-3 * F);
  EXPECT_EQ(at(r.friction_x, 4.0), 0.0);
}

TEST(Friction, ItsKeysAreChecked) {
  const auto refusal = [](const std::vector<std::string>& sets) -> std::string {
    try {
      (void)pressed(0.0, sets);
      return "accepted";
    } catch (const std::exception& e) {
      return e.what();
    }
  };
  EXPECT_EQ(refusal({}), "accepted");
  const std::string kinetic = refusal({"environment.surface.friction.kinetic=0.6"});
  EXPECT_NE(kinetic.find("environment.surface.friction.kinetic: expected at most friction.static"),
            std::string::npos)
      << kinetic;
  const std::string off = refusal({"environment.surface.friction={static: 0, kinetic: 0, stiffness: 5000}"});
  EXPECT_NE(off.find("environment.surface.friction.stiffness: used with"), std::string::npos) << off;
  const std::string negative = refusal({"environment.surface.friction.static=-1"});
  EXPECT_NE(negative.find("environment.surface.friction.static"), std::string::npos) << negative;
}

}  // namespace
}  // namespace quadforce
