// The discrete admittance filter against the analytic step response of 1/(a s^2 + b s + k).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "quadforce/control/admittance_filter.hpp"

namespace quadforce {
namespace {

// Unit-step response of 1/(a s^2 + b s + k), k > 0, distinct roots (real or complex).
double analytic_step(const AdmittanceParams& p, double t) {
  using C = std::complex<double>;
  const C disc = std::sqrt(C(p.b * p.b - 4.0 * p.a * p.k));
  const C r1 = (-p.b + disc) / (2.0 * p.a);
  const C r2 = (-p.b - disc) / (2.0 * p.a);
  const C y = (1.0 + (r2 * std::exp(r1 * t) - r1 * std::exp(r2 * t)) / (r1 - r2)) / p.k;
  return y.real();
}

void expect_matches_analytic(const AdmittanceParams& p, double dt, double horizon) {
  AdmittanceFilter f(p, dt);
  const int n = static_cast<int>(std::lround(horizon / dt));
  double worst = 0.0;
  double scale = 0.0;
  for (int i = 1; i <= n; ++i) {
    const double y = f.step(1.0);
    const double exact = analytic_step(p, i * dt);
    worst = std::max(worst, std::abs(y - exact));
    scale = std::max(scale, std::abs(exact));
  }
  EXPECT_LT(worst, 1e-9 * scale) << "dt = " << dt;
}

TEST(AdmittanceFilter, PaperFilterStepResponseIsExactAtAnyPeriod) {
  const AdmittanceParams paper{1.0, 400.0, 1.0};  // Q(s) = 1/(s^2 + 400 s + 1)
  for (double dt : {1e-4, 1e-3, 5e-3, 1e-2, 5e-2, 0.2}) expect_matches_analytic(paper, dt, 20.0);
}

TEST(AdmittanceFilter, UnderdampedFilterStepResponseIsExact) {
  const AdmittanceParams ringing{1.0, 4.0, 400.0};  // wn = 20 rad/s, zeta = 0.1
  for (double dt : {1e-3, 1e-2, 3e-2}) expect_matches_analytic(ringing, dt, 3.0);
}

TEST(AdmittanceFilter, ExplicitEulerWouldDivergeWhereTheExactStepDoesNot) {
  // Why the filter is discretised exactly: Euler on x_dot = A x + B u with b/a = 400 is
  // unstable for dt > 2a/b = 5 ms. Shown here at 10 ms next to the exact step.
  const AdmittanceParams paper{1.0, 400.0, 1.0};
  const double dt = 0.01;
  double y = 0.0;
  double v = 0.0;
  for (int i = 0; i < 200; ++i) {
    const double a = 1.0 - 400.0 * v - y;
    y += dt * v;
    v += dt * a;
  }
  EXPECT_GT(std::abs(y), 1e10);  // Euler blew up in 2 s
  AdmittanceFilter f(paper, dt);
  double exact = 0.0;
  for (int i = 0; i < 200; ++i) exact = f.step(1.0);
  EXPECT_NEAR(exact, analytic_step(paper, 2.0), 1e-12);
}

TEST(AdmittanceFilter, ForwardEulerOptionIsStableBelowFiveMillisecondsOnly) {
  AdmittanceParams euler{1.0, 400.0, 1.0};
  euler.discretisation = FilterDiscretisation::kForwardEuler;
  // Phi = I + A T: the fast eigenvalue 1 - 399.9975 T leaves the unit circle for T > 5.00003 ms.
  AdmittanceFilter fine(euler, 0.004);
  AdmittanceFilter coarse(euler, 0.006);
  double y_fine = 0.0;
  double y_coarse = 0.0;
  for (int i = 0; i < 2000; ++i) {
    y_fine = fine.step(1.0);
    y_coarse = coarse.step(1.0);
  }
  EXPECT_NEAR(y_fine, analytic_step(AdmittanceParams{1.0, 400.0, 1.0}, 8.0), 1e-4);
  EXPECT_GT(std::abs(y_coarse), 1e6);
}

TEST(AdmittanceFilter, SteadyStateGainIsOneOverK) {
  AdmittanceFilter f(AdmittanceParams{1.0, 40.0, 4.0}, 0.01);
  double y = 0.0;
  for (int i = 0; i < 20000; ++i) y = f.step(2.0);
  EXPECT_NEAR(y, 0.5, 1e-9);
  f.reset();
  EXPECT_EQ(f.output(), 0.0);
}

TEST(AdmittanceFilter, RejectsANonPositivePeriodOrInertia) {
  EXPECT_THROW(AdmittanceFilter(AdmittanceParams{1.0, 1.0, 1.0}, 0.0), std::invalid_argument);
  EXPECT_THROW(AdmittanceFilter(AdmittanceParams{0.0, 1.0, 1.0}, 0.01), std::invalid_argument);
}

}  // namespace
}  // namespace quadforce
