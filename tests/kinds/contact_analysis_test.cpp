// The linearised contact loop (kinds/contact_analysis.hpp) against closed forms: the PD loop on
// the spring, the PID's cubic, the rotor lag, the quasi-static force time constant of
// docs/equations.md, the sign that makes the loop unstable, and the sampled loop. Its agreement
// with the simulator is in tests/scenarios/contact_analysis_sim_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <stdexcept>

#include "quadforce/kinds/contact_analysis.hpp"

namespace quadforce {
namespace {

using cd = std::complex<double>;

/// The paper's loop (Table 2, paper-force): m = 1 kg, k_e = 1000 N/m, PID 30/0.1/30 with the
/// derivative on the error, Q(s) = 1/(s^2 + 400 s + 1) in force_error.
ContactLoopParams paper() {
  ContactLoopParams p;
  p.mass_kg = p.controller_mass_kg = 1.0;
  p.altitude = PidGains{30.0, 0.1, 30.0};
  p.derivative = DerivativeSource::kError;
  p.stiffness_N_per_m = 1000.0;
  p.damping_N_s_per_m = 0.0;
  p.mode = ForceControlMode::kForceError;
  p.filter = AdmittanceParams{1.0, 400.0, 1.0};
  p.control_dt_s = 0.001;
  return p;
}

/// |p(s)| / (sum of |c_i s^i|): a root of the polynomial (coefficients from the highest power)
/// gives the eigensolver's backward error, n eps ||A|| / |s| ~ 1e-12 for ||A|| ~ 1e3.
double relative_residual(const std::vector<double>& c, cd s) {
  cd value = 0.0;
  double scale = 0.0;
  for (double ci : c) {
    value = value * s + ci;
  }
  cd power = 1.0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) {
    scale += std::abs(*it * power);
    power *= s;
  }
  return std::abs(value) / scale;
}

TEST(ContactAnalysis, WithoutFilterThePdLoopOnTheSpringHasTheClosedFormPoles) {
  // m z'' = m (kp (0 - z) - kd z') - (k_e z + c_e z'):  m s^2 + (m kd + c_e) s + (m kp + k_e).
  ContactLoopParams p = paper();
  p.mode = ForceControlMode::kNone;
  p.altitude = PidGains{30.0, 0.0, 8.0};
  p.mass_kg = p.controller_mass_kg = 1.5;
  p.damping_N_s_per_m = 5.0;
  for (DerivativeSource d : {DerivativeSource::kError, DerivativeSource::kMeasurement}) {
    p.derivative = d;  // z_cmd does not move without the filter: the same loop
    const ContactAnalysis a = analyze_contact(p);
    ASSERT_EQ(a.poles.size(), 2u);
    const double m = 1.5, c1 = m * 8.0 + 5.0, c0 = m * 30.0 + 1000.0;
    const cd root = (-c1 + std::sqrt(cd(c1 * c1 - 4 * m * c0))) / (2 * m);
    EXPECT_NEAR(a.poles[0].s.real(), root.real(), 1e-12 * std::abs(root));
    EXPECT_NEAR(std::abs(a.poles[0].s.imag()), std::abs(root.imag()), 1e-12 * std::abs(root));
    EXPECT_EQ(a.poles[0].s, std::conj(a.poles[1].s));
    // zeta = c1 / (2 sqrt(m c0)), omega_n = sqrt(c0 / m).
    ASSERT_TRUE(a.poles[0].damping_ratio.has_value());
    EXPECT_NEAR(*a.poles[0].damping_ratio, c1 / (2 * std::sqrt(m * c0)), 1e-12);
    EXPECT_NEAR(a.poles[0].natural_frequency_rad_s, std::sqrt(c0 / m), 1e-12 * std::sqrt(c0 / m));
    EXPECT_TRUE(a.stable);
    EXPECT_EQ(a.state_names, (std::vector<std::string>{"z", "z_rate"}));
  }
}

TEST(ContactAnalysis, TheIntegralAndTheRotorLagAddTheirFactorsToTheCharacteristicPolynomial) {
  ContactLoopParams p = paper();
  p.mode = ForceControlMode::kNone;
  p.damping_N_s_per_m = 3.0;
  const double m = 1.0, kp = 30.0, ki = 0.1, kd = 30.0, ke = 1000.0, ce = 3.0;
  // PID: s (m s^2 + (m kd + c_e) s + m kp + k_e) + m ki.
  const ContactAnalysis pid = analyze_contact(p);
  ASSERT_EQ(pid.poles.size(), 3u);
  for (const ContactPole& pole : pid.poles) {
    EXPECT_LT(relative_residual({m, m * kd + ce, m * kp + ke, m * ki}, pole.s), 1e-10) << pole.s;
  }
  // Lag tau: (tau s + 1) s (m s^2 + c_e s + k_e) + m (kd s^2 + kp s + ki).
  p.motor_time_constant_s = 0.03;
  const double tau = 0.03;
  const ContactAnalysis lag = analyze_contact(p);
  ASSERT_EQ(lag.poles.size(), 4u);
  EXPECT_EQ(lag.state_names[2], "thrust_accel");
  const std::vector<double> poly{tau * m, tau * ce + m, tau * ke + ce + m * kd, ke + m * kp, m * ki};
  for (const ContactPole& pole : lag.poles) {
    EXPECT_LT(relative_residual(poly, pole.s), 1e-10) << pole.s;
  }
}

/// The quasi-static force time constant (docs/analysis.md): the altitude loop, fast next to the
/// filter, is a spring k_s = k_e m kp / (m kp + k_e) with a lead tau_z = delta kd / kp -
/// m kd / (m kp + k_e) (delta = 1 with the derivative on the error); the filter's slow pole is
/// then -(k + k_s) / (b + k_s tau_z).
double quasi_static_time_constant(const ContactLoopParams& p) {
  const double m = p.mass_kg, kp = p.altitude.kp, kd = p.altitude.kd, ke = p.stiffness_N_per_m;
  const double ks = ke * m * kp / (m * kp + ke);
  const double delta = p.derivative == DerivativeSource::kError ? 1.0 : 0.0;
  const double tau_z = delta * kd / kp - m * kd / (m * kp + ke);
  return (p.filter.b + ks * tau_z) / (p.filter.k + ks);
}

TEST(ContactAnalysis, WithoutIntegralTheForceTimeConstantIsTheQuasiStaticOne) {
  // Neglected: the filter's a s^2 (relative a (k + k_s) / b^2 ~ 2e-4) and the altitude loop's
  // second-order terms (relative |s| times its time scale kd / (kp + k_e / m) ~ 0.07 x 0.03):
  // together well under 1 %.
  ContactLoopParams p = paper();
  p.altitude.ki = 0.0;
  for (DerivativeSource d : {DerivativeSource::kMeasurement, DerivativeSource::kError}) {
    p.derivative = d;
    const ContactAnalysis a = analyze_contact(p);
    const double expected = quasi_static_time_constant(p);
    EXPECT_NEAR(a.force_time_constant_s, expected, 0.01 * expected);
    EXPECT_TRUE(a.stable);
    EXPECT_EQ(a.force_dominant, a.slowest);  // no integral: the filter's pole is the slowest
  }
  // The brief's b / k_s (the measurement derivative, k << k_s): about 13 s.
  p.derivative = DerivativeSource::kMeasurement;
  EXPECT_NEAR(analyze_contact(p).force_time_constant_s, 13.25, 0.05);
}

TEST(ContactAnalysis, ThePaperLoopsForcePoleIsTheFiltersNotTheSlowerIntegralOne) {
  const ContactAnalysis a = analyze_contact(paper());
  ASSERT_EQ(a.poles.size(), 5u);  // z, z_rate, integral, y, y_rate
  EXPECT_TRUE(a.stable);
  // The integral's pole, k_i / k_p ~ 1/300 s^-1, is the slowest but carries little force.
  EXPECT_NEAR(a.poles[a.slowest].time_constant_s, 295.0, 5.0);
  EXPECT_NE(a.force_dominant, a.slowest);
  // Between the quasi-static 14.2 s without integral and 16 s: the integral stiffens the
  // altitude loop slowly, which lengthens the filter's pole a little.
  EXPECT_GT(a.force_time_constant_s, quasi_static_time_constant(paper()));
  EXPECT_LT(a.force_time_constant_s, 16.0);
  // The fast filter pole -b/a and the altitude loop's pair.
  EXPECT_NEAR(a.poles.back().s.real(), -400.2, 0.1);
  EXPECT_TRUE(a.poles[a.force_dominant].s.imag() == 0.0);
}

TEST(ContactAnalysis, TheLiteralEpsilonSignIsPositiveFeedback) {
  ContactLoopParams p = paper();
  p.correction_sign = CorrectionSign::kLiteralEpsilon;
  const ContactAnalysis a = analyze_contact(p);
  EXPECT_FALSE(a.stable);
  EXPECT_FALSE(a.sampled_stable);
  // The same quasi-static reasoning with sigma = +1: s ~ (k_s - k) / (b - k_s tau_z) > 0.
  EXPECT_GT(a.poles[0].s.real(), 0.05);
  EXPECT_EQ(a.poles[0].s.imag(), 0.0);
}

TEST(ContactAnalysis, TheSampledLoopHasTheContinuousPolesMappedByExpForAShortPeriod) {
  // At 1 ms each sampled pole z is e^{s_d T} with s_d near a continuous pole s: the hold delays
  // the command by about T/2, which moves a pole by about |s| w_max T / 2 (w_max = 400 1/s, the
  // fastest pole, the filter's), relative 0.2.
  const ContactAnalysis a = analyze_contact(paper());
  EXPECT_TRUE(a.sampled_stable);
  ASSERT_EQ(a.sampled_poles.size(), a.poles.size());
  const double T = 0.001, w_max = 400.0;
  for (const ContactPole& pole : a.poles) {
    double nearest = 1e300;
    for (const cd& z : a.sampled_poles) nearest = std::min(nearest, std::abs(std::log(z) / T - pole.s));
    EXPECT_LT(nearest, std::abs(pole.s) * w_max * T / 2) << pole.s;
  }
}

TEST(ContactAnalysis, ALongControlPeriodOnAStiffSurfaceIsUnstableOnlyWhenSampled) {
  // k_e = 1e4 N/m: the contact mode near sqrt(k_e / m) = 100 rad/s turns 5 rad per 50 ms period,
  // past Nyquist (pi): the held command acts out of phase. At 10 ms (1 rad) it is followed. The
  // simulator agrees (tests/scenarios/contact_analysis_sim_test.cpp).
  ContactLoopParams p = paper();
  p.stiffness_N_per_m = 1e4;
  p.control_dt_s = 0.05;
  const ContactAnalysis slow = analyze_contact(p);
  EXPECT_TRUE(slow.stable);
  EXPECT_FALSE(slow.sampled_stable);
  EXPECT_GT(slow.sampled_spectral_radius, 1.0);
  p.control_dt_s = 0.01;
  EXPECT_TRUE(analyze_contact(p).sampled_stable);
}

TEST(ContactAnalysis, RefusesLoopsTheModelDoesNotCover) {
  Scenario s;
  s.controller_kind = "other";
  EXPECT_THROW(contact_loop_params(s), std::invalid_argument);
  s.controller_kind = "paper";
  s.plant.surface.normal_W = Vec3(1.0, 0.0, 0.0);
  try {
    contact_loop_params(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("environment.surface.normal"), std::string::npos);
  }
  s.plant.surface.normal_W = Vec3(0.0, 0.0, -1.0);
  s.plant.surface.stiffness_N_per_m = 0.0;
  EXPECT_THROW(contact_loop_params(s), std::invalid_argument);
  s.plant.surface.stiffness_N_per_m = 1000.0;
  EXPECT_NO_THROW(analyze_contact(s));
}

}  // namespace
}  // namespace quadforce
