// `quadforce analyze`'s model (kinds/contact_analysis.hpp) against the simulator, on the shipped
// paper-force: the predicted force time constant is the simulated one, and the sign the
// analysis calls unstable runs away in simulation.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/kinds/contact_analysis.hpp"
#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/engine/simulator.hpp"

namespace quadforce {
namespace {

Scenario builtin(const std::string& name, const std::vector<std::string>& sets = {}) {
  return io::load_scenario(*io::builtin_source(name), sets);
}

/// (t, f_e) at each sample.
struct ForceRecorder final : SampleSink {
  std::vector<double> t, f;
  void on_sample(const Sample& s) override {
    t.push_back(s.t_s);
    f.push_back(s.contact.normal_force_N);
  }
};

ForceRecorder simulate(const Scenario& s, RunSummary* summary) {
  ForceRecorder rec;
  PaperController c(paper_controller_params(s));
  *summary = Simulator(s).run(c, &rec);
  return rec;
}

/// The first sample index at or after t.
std::size_t at(const ForceRecorder& rec, double t) {
  std::size_t i = 0;
  while (i + 1 < rec.t.size() && rec.t[i] < t) ++i;
  return i;
}

TEST(ContactAnalysisAgainstSimulation, PaperForcesPredictedTimeConstantIsTheSimulatedOne) {
  // 30 s, samples every 10 ms: first contact at 10.008 s, then the slow rise toward 5 N.
  const Scenario s = builtin("paper-force", {"duration=30", "output.dt=0.01"});
  const ContactAnalysis a = analyze_contact(s);
  ASSERT_TRUE(a.stable);
  const double tau = a.force_time_constant_s;
  // About 13 s: b / (k + k_s) = 13.3 s with k_s = (1/k_e + 1/(m kp))^-1 = 29 N/m (docs/equations.md),
  // lengthened by the derivative on the error's lead and the integral (docs/analysis.md).
  EXPECT_GT(tau, 13.0);
  EXPECT_LT(tau, 16.0);

  RunSummary r;
  const ForceRecorder rec = simulate(s, &r);
  ASSERT_TRUE(r.contact_time_s.has_value());
  // From 1 s after contact (the fast modes, <= 0.07 s, and the impact have died out 14 times
  // over), the time for the error f_d - f to fall by e.
  const double f_d = 5.0;
  const std::size_t start = at(rec, *r.contact_time_s + 1.0);
  const double e0 = f_d - rec.f[start];
  ASSERT_GT(e0, 1.0);
  std::size_t end = start;
  while (end < rec.t.size() && f_d - rec.f[end] > e0 / std::exp(1.0)) ++end;
  ASSERT_LT(end, rec.t.size()) << "the error did not fall by e within the run";
  const double simulated = rec.t[end] - rec.t[start];
  // Tolerance: the second slow mode (the integral's, 1/|s| ~ 295 s), excited by the integral
  // built up during the climb, shares the window: with a share rho of the error in it the e-fold
  // time moves by about rho. The contact is kept, the yaw ramp (from 20 s) does not tilt the
  // vehicle (checked below) and no limit saturates: the model's neglected terms are absent.
  // 5 % covers rho up to 0.05; the measured difference is 2 %.
  EXPECT_NEAR(simulated, tau, 0.05 * tau) << "simulated " << simulated << " s, predicted " << tau;
  EXPECT_EQ(r.max_tilt_rad, 0.0);
}

TEST(ContactAnalysisAgainstSimulation, TheSignTheAnalysisCallsUnstableLosesTheContact) {
  // eq. (12) verbatim: the analysis finds a real pole s+ > 0 (positive feedback: a force
  // deficit lowers the reference). In simulation the impact's first dip in force is amplified
  // at once: the vehicle leaves the ceiling within a second and never returns, and off the
  // ceiling the filter integrates the whole deficit, a y'' + b y' + k y = -f_d, so z_cmd and z
  // sink at f_d / b (k t << b: k = 1 N/m over 20 s against b = 400 N s/m).
  const Scenario s =
      builtin("paper-force", {"duration=40", "output.dt=0.01",
                              "force_control.correction_sign=literal_epsilon"});
  const ContactAnalysis a = analyze_contact(s);
  ASSERT_FALSE(a.stable);
  ASSERT_GT(a.poles[0].s.real(), 0.0);
  EXPECT_EQ(a.force_dominant, 0u);

  ForceRecorder rec;  // and z (m) beside it
  std::vector<double> z;
  struct Both final : SampleSink {
    ForceRecorder* f;
    std::vector<double>* z;
    void on_sample(const Sample& x) override {
      f->on_sample(x);
      z->push_back(x.state.p_W_m.z());
    }
  } both;
  both.f = &rec;
  both.z = &z;
  PaperController c(paper_controller_params(s));
  const RunSummary r = Simulator(s).run(c, &both);
  ASSERT_TRUE(r.contact_time_s.has_value());
  for (std::size_t i = at(rec, *r.contact_time_s + 1.0); i < rec.t.size(); ++i) {
    ASSERT_EQ(rec.f[i], 0.0) << "in contact again at t = " << rec.t[i];
  }
  const double f_d = 5.0, b = 400.0;
  const std::size_t i20 = at(rec, 20.0), i30 = at(rec, 30.0);
  const double sink_rate = (z[i30] - z[i20]) / (rec.t[i30] - rec.t[i20]);
  // 5 %: the filter's k y term, which the rate f_d / b neglects, reaches k y / f_d = 1 N/m x
  // 0.25 m / 5 N = 5 % by 30 s (y ~ f_d / b x 20 s) and is less before; the altitude loop
  // follows the slow ramp with its integral. Measured: 3 %.
  EXPECT_NEAR(sink_rate, -f_d / b, 0.05 * f_d / b);
}

TEST(ContactAnalysisAgainstSimulation, ASampledLoopTheAnalysisCallsUnstableBouncesOnTheCeiling) {
  // k_e = 1e4 N/m held over 50 ms: the continuous model is stable, the sampled one is not (its
  // contact mode near 100 rad/s turns past Nyquist). In simulation the force then oscillates
  // through zero: the vehicle bounces, losing the ceiling again and again. At 10 ms, which the
  // analysis calls stable, the contact is kept once the impact has passed.
  for (const char* dt : {"0.05", "0.01"}) {
    SCOPED_TRACE(dt);
    const Scenario s = builtin("paper-force", {"duration=20", "output.dt=0.01",
                                               "environment.surface.stiffness=1e4",
                                               std::string("control_dt=") + dt});
    const ContactAnalysis a = analyze_contact(s);
    EXPECT_TRUE(a.stable);
    RunSummary r;
    const ForceRecorder rec = simulate(s, &r);
    int losses = 0;
    for (std::size_t i = at(rec, 12.0) + 1; i < rec.t.size(); ++i) {
      losses += rec.f[i - 1] > 0.0 && rec.f[i] == 0.0;
    }
    if (!a.sampled_stable) {
      EXPECT_GT(losses, 10);  // measured: 78 in 8 s
    } else {
      EXPECT_EQ(losses, 0);
    }
    EXPECT_EQ(std::string(dt) == "0.05", !a.sampled_stable);
  }
}

TEST(ContactAnalysisHybrid, TheResidualLoopKeepsItsTimeConstantFromFoamToConcrete) {
  // force-robust's residual loop is designed for tau = 1.5 s: b = (tau - kd/kp) k_s(k^), with
  // k^ = k_e once estimated. Quasi-statically its pole is -1/tau whatever k_e; the contact
  // mode's finite speed moves it by a few % on foam (k_e = 100 N/m: contact mode ~5 1/s).
  for (const char* k : {"100", "1000", "100000"}) {
    SCOPED_TRACE(k);
    const ContactAnalysis a = analyze_contact(
        contact_loop_params(builtin("force-robust", {std::string("environment.surface.stiffness=") + k})));
    EXPECT_TRUE(a.stable);
    bool found = false;
    for (const ContactPole& p : a.poles) {
      if (p.s.imag() == 0.0 && std::abs(p.time_constant_s - 1.5) < 0.1 * 1.5) found = true;
    }
    EXPECT_TRUE(found) << "no pole near -1/1.5 1/s";
  }
}

TEST(ContactAnalysisHybrid, AFixedWrongStiffnessLeavesTheResidualLoopToDoTheWork) {
  // With k^ fixed at 1000 N/m on a 100 N/m foam the reference sits short and the residual loop
  // brings the force in (overshooting once: the two residual poles are close, at 1.04 s and
  // 0.59 s here); once the faster has died out, the error decays with the analysis's dominant
  // time constant. Measured from 4 s to 7 s after contact (the 0.59 s mode down by e^-7).
  const Scenario s = builtin("force-robust", {"environment.surface.stiffness=100",
                                              "force_control.hybrid.stiffness=fixed"});
  const ContactAnalysis a = analyze_contact(contact_loop_params(s));
  RunSummary summary;
  const ForceRecorder rec = simulate(s, &summary);
  ASSERT_TRUE(summary.contact_time_s);
  const double t0 = *summary.contact_time_s + 4.0, t1 = t0 + 3.0;
  const double e0 = rec.f[at(rec, t0)] - 5.0, e1 = rec.f[at(rec, t1)] - 5.0;
  ASSERT_GT(e0, 0.0);  // above f_d after the overshoot, and decaying
  ASSERT_GT(e1, 0.0);
  const double tau_simulated = (t1 - t0) / std::log(e0 / e1);
  EXPECT_NEAR(tau_simulated, a.force_time_constant_s, 0.1 * a.force_time_constant_s);
}

}  // namespace
}  // namespace quadforce
