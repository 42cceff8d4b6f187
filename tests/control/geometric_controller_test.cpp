// The SE(3) law (control/geometric_controller.hpp) driven directly: its hover equilibrium, the
// sign and size of its moments, its tilt limit, its rotor allocation against the plant's, and
// its tracking of a circle in free flight against the plant (model/plant.hpp) with the
// reference's analytic derivatives, as Lee, Leok and McClamroch's exponential stability says.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "quadforce/control/geometric_controller.hpp"
#include "quadforce/model/math.hpp"
#include "quadforce/model/plant.hpp"

namespace quadforce {
namespace {

/// The paper's vehicle (m = 1 kg, l = 0.25 m, C = 0.0383 m, J = diag(0.0128, 0.0128, 0.0232)).
GeometricControllerModel paper_vehicle() {
  GeometricControllerModel m;
  m.flight = FlightControllerModel{1.0, 9.81, 0.25, 0.0383};
  return m;
}

/// The flat state of p, v, q, w.
struct Flat {
  double x[13] = {};
};
Flat flat(const Vec3& p, const Vec3& v, const Quat& q, const Vec3& w) {
  Flat f;
  for (int i = 0; i < 3; ++i) {
    f.x[i] = p[i];
    f.x[3 + i] = v[i];
    f.x[10 + i] = w[i];
  }
  f.x[6] = q.x();
  f.x[7] = q.y();
  f.x[8] = q.z();
  f.x[9] = q.w();
  return f;
}

GeometricReference<double> hold(const Vec3& p, double yaw) {
  GeometricReference<double> r{};
  for (int i = 0; i < 3; ++i) r.p_W_m[i] = p[i];
  r.yaw_rad = yaw;
  return r;
}

const double kNoForce[3] = {0.0, 0.0, 0.0};

TEST(GeometricLaw, AtTheReferenceWithZeroErrorItHoversWithMgAndNoMoment) {
  const GeometricCoefficients<double> c = geometric_coefficients({}, paper_vehicle());
  for (const double yaw : {0.0, 0.7, -2.5}) {
    const Vec3 p(0.3, -1.0, 2.0);
    const Flat s = flat(p, Vec3::Zero(), quaternion_from_euler({0.0, 0.0, yaw}), Vec3::Zero());
    const GeometricLawOutput<double> o = geometric_law(c, s.x, hold(p, yaw), kNoForce);
    EXPECT_NEAR(o.U[0], 1.0 * 9.81, 1e-12) << yaw;
    for (int i = 1; i < 4; ++i) EXPECT_NEAR(o.U[i], 0.0, 1e-12) << yaw;
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(o.rotor_forces_N[i], 9.81 / 4.0, 1e-12) << yaw;
  }
}

TEST(GeometricLaw, ItTracksTheToolPointAndHoldsItWhateverTheAttitude) {
  // r_B = 0.3 m ahead. Pitched nose down by 0.47 rad with the tool, not the centre of gravity,
  // at the reference and at rest: no position error, so F_d = m g e3 exactly; the centre of
  // gravity sits 0.3 sin 0.47 = 0.136 m above the tool.
  GeometricControllerModel model = paper_vehicle();
  model.flight.tool_offset_B_m[0] = 0.3;
  const GeometricCoefficients<double> c = geometric_coefficients({}, model);
  const double theta = 0.47;
  const Quat q = quaternion_from_euler({0.0, theta, 0.0});
  const Vec3 tool(1.02, 0.0, 1.5);
  const Vec3 p = tool - q.toRotationMatrix() * Vec3(0.3, 0.0, 0.0);
  EXPECT_NEAR(p.z() - tool.z(), 0.3 * std::sin(theta), 1e-15);
  const GeometricLawOutput<double> o =
      geometric_law(c, flat(p, Vec3::Zero(), q, Vec3::Zero()).x, hold(tool, 0.0), kNoForce);
  EXPECT_NEAR(o.F_d_W_N[0], 0.0, 1e-12);
  EXPECT_NEAR(o.F_d_W_N[1], 0.0, 1e-12);
  EXPECT_NEAR(o.F_d_W_N[2], 9.81, 1e-12);
  // Turning at 1 rad/s about z_B moves the tool at Omega x r_B = 0.3 m/s to the left: damped by
  // k_v, a force to the right.
  const GeometricLawOutput<double> turning = geometric_law(
      c, flat(tool - Vec3(0.3, 0, 0), Vec3::Zero(), Quat::Identity(), Vec3(0, 0, 1.0)).x,
      hold(tool, 0.0), kNoForce);
  EXPECT_NEAR(turning.F_d_W_N[1], -GeometricGains{}.k_v_N_s_per_m * 0.3, 1e-12);
}

TEST(GeometricLaw, AnAttitudeErrorGivesTheRestoringMomentMinusKrSinAngle) {
  // Level reference, the body rolled by phi about x_B: R_d = I, e_R = (sin phi, 0, 0) and
  // M = -k_R e_R (the thrust direction stays e3: F_d = m g e3).
  const GeometricGains g;
  const GeometricCoefficients<double> c = geometric_coefficients(g, paper_vehicle());
  const double phi = 0.1;
  const Flat s = flat(Vec3::Zero(), Vec3::Zero(), quaternion_from_euler({phi, 0.0, 0.0}),
                      Vec3::Zero());
  const GeometricLawOutput<double> o = geometric_law(c, s.x, hold(Vec3::Zero(), 0.0), kNoForce);
  EXPECT_NEAR(o.e_R[0], std::sin(phi), 1e-15);
  EXPECT_NEAR(o.U[1], -g.k_R_Nm_per_rad * std::sin(phi), 1e-12);
  EXPECT_NEAR(o.U[2], 0.0, 1e-15);
  EXPECT_NEAR(o.U[3], 0.0, 1e-15);
  // The thrust is F_d . R e3 = m g cos phi.
  EXPECT_NEAR(o.U[0], 9.81 * std::cos(phi), 1e-12);
  // A yaw error psi about z: e_R = (0, 0, sin psi), M_z = -k_R sin psi.
  const Flat y = flat(Vec3::Zero(), Vec3::Zero(), quaternion_from_euler({0.0, 0.0, 0.2}),
                      Vec3::Zero());
  const GeometricLawOutput<double> oy = geometric_law(c, y.x, hold(Vec3::Zero(), 0.0), kNoForce);
  EXPECT_NEAR(oy.U[3], -g.k_R_Nm_per_rad * std::sin(0.2), 1e-12);
}

TEST(GeometricLaw, APositionErrorTiltsTheThrustTowardTheReferenceWithinMaxTilt) {
  const GeometricGains g;
  const GeometricCoefficients<double> c = geometric_coefficients(g, paper_vehicle());
  const Flat s = flat(Vec3::Zero(), Vec3::Zero(), Quat::Identity(), Vec3::Zero());
  // 0.2 m ahead: F_d = (k_x 0.2, 0, m g), b3_d its direction (below max_tilt).
  const GeometricLawOutput<double> small = geometric_law(c, s.x, hold(Vec3(0.2, 0, 0), 0.0), kNoForce);
  const double fx = g.k_x_N_per_m * 0.2;
  EXPECT_NEAR(small.b3_d_W[0], fx / std::hypot(fx, 9.81), 1e-15);
  EXPECT_NEAR(small.b3_d_W[2], 9.81 / std::hypot(fx, 9.81), 1e-15);
  // Pitching nose down (positive pitch) tilts the thrust toward +x: the moment about y_B > 0.
  EXPECT_GT(small.U[2], 0.0);
  // 5 m to the left (+y): F_d leans atan(80 / 9.81) = 83 deg; b3_d is held at max_tilt.
  const GeometricLawOutput<double> far = geometric_law(c, s.x, hold(Vec3(0, 5.0, 0), 0.0), kNoForce);
  EXPECT_NEAR(std::acos(far.b3_d_W[2]), g.max_tilt_rad, 1e-12);
  EXPECT_NEAR(far.b3_d_W[0], 0.0, 1e-15);
  EXPECT_GT(far.b3_d_W[1], 0.0);
  // Toward +y is a negative roll (left side down): the moment about x_B < 0.
  EXPECT_LT(far.U[1], 0.0);
  // Asking for a fall faster than g: F_d straight down, b3_d stays up.
  const GeometricLawOutput<double> down = geometric_law(c, s.x, hold(Vec3(0, 0, -5.0), 0.0), kNoForce);
  EXPECT_EQ(down.b3_d_W[2], 1.0);
  EXPECT_LT(down.U[0], 0.0);  // the thrust asked for is F_d . e3 < 0 (the rotors' limits bound it)
}

TEST(GeometricLaw, ItsRotorForcesProduceItsWrenchThroughThePlantsAllocation) {
  const GeometricCoefficients<double> c = geometric_coefficients({}, paper_vehicle());
  const Flat s = flat(Vec3(0.1, 0.2, 0.3), Vec3(0.5, -0.2, 0.1),
                      quaternion_from_euler({0.2, -0.1, 0.4}), Vec3(0.3, -0.5, 0.2));
  const GeometricLawOutput<double> o = geometric_law(c, s.x, hold(Vec3(1, -1, 2), 0.1), kNoForce);
  const RotorMixer mixer(0.25, 0.0383);
  const Vec4 U = mixer.wrench(Vec4(o.rotor_forces_N[0], o.rotor_forces_N[1], o.rotor_forces_N[2],
                                   o.rotor_forces_N[3]));
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(U[i], o.U[i], 1e-12 * (1.0 + std::abs(o.U[i])));
}

/// A circle of radius r and period T at height h: p_d(t) and its first four derivatives.
struct Circle {
  double r = 1.0, T = 4.0, h = 2.0;
  double w() const { return 2.0 * kPi / T; }
  /// The k-th derivative of p_d at t.
  Vec3 d(int k, double t) const {
    const double a = w() * t;
    const double s = std::pow(w(), k) * r;
    switch (k % 4) {
      case 0: return Vec3(s * std::cos(a), s * std::sin(a), k == 0 ? h : 0.0);
      case 1: return Vec3(-s * std::sin(a), s * std::cos(a), 0.0);
      case 2: return Vec3(-s * std::cos(a), -s * std::sin(a), 0.0);
      default: return Vec3(s * std::sin(a), -s * std::cos(a), 0.0);
    }
  }
};

/// The attitude the reference itself asks for (yaw 0): b3 along m (a_d + g e3).
Mat3 flat_attitude(const Circle& c, double t) {
  const Vec3 F = c.d(2, t) + Vec3(0, 0, 9.81);
  const Vec3 b3 = F.normalized();
  const Vec3 b2 = b3.cross(Vec3::UnitX()).normalized();
  Mat3 R;
  R.col(0) = b2.cross(b3);
  R.col(1) = b2;
  R.col(2) = b3;
  return R;
}

/// Omega_d = vee(R_d^T dR_d/dt) by a central difference of the analytic R_d (step h s).
Vec3 flat_rate(const Circle& c, double t, double h = 1e-5) {
  const Mat3 dR = (flat_attitude(c, t + h) - flat_attitude(c, t - h)) / (2.0 * h);
  const Mat3 W = flat_attitude(c, t).transpose() * dR;
  return Vec3(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1)) / 2.0;
}

TEST(GeometricLaw, TracksACircleInFreeFlightWithTheErrorDecayingAsItsDesign) {
  // Radius 1 m, period 4 s (1.57 m/s, 2.47 m/s^2: a tilt of 14 deg), at 2 m, yaw 0; the paper's
  // vehicle in free space, control and RK4 at 1 kHz. Start on the reference's velocity and
  // attitude, 0.1 m off it in x and 0.05 m in y and z: |e_0| = 0.122 m.
  const Circle circle;
  PlantModel model;
  model.surface.stiffness_N_per_m = 0.0;  // free flight
  model.surface.point_W_m = Vec3(0, 0, 1e9);
  const Plant plant(model);
  const GeometricGains g;
  const GeometricCoefficients<double> c = geometric_coefficients(g, paper_vehicle());
  VehicleState x;
  const Vec3 e0(0.1, 0.05, 0.05);
  x.p_W_m = circle.d(0, 0.0) + e0;
  x.v_W_m_s = circle.d(1, 0.0);
  x.q_WB = Quat(flat_attitude(circle, 0.0));
  x.w_B_rad_s = flat_rate(circle, 0.0);
  const double dt = 0.001;
  // With the attitude exact, e_x obeys m e'' = -k_x e - k_v e' (w_x = 4 rad/s, zeta = 1):
  // |e(t)| = |e_0| (1 + w_x t) exp(-w_x t) from rest, never above |e_0|. The attitude loop
  // (w_R = 20 rad/s) lags the thrust direction F_d asks for; the bound allows the error that a
  // direction error of the initial k_x |e_0| / (m g) = 0.2 rad held for 2 / w_R = 0.1 s adds:
  // (1/2) k_x |e_0| / m (0.1 s)^2 = 9.8 mm.
  // The attitude loop (w_R = 20 rad/s, critically damped) turns the thrust direction toward
  // the one F_d asks for through w_R^2 / (s + w_R)^2; linearised, the horizontal error then obeys
  //   s^2 (s + 20)^2 + 400 (k_v s + k_x) / m = s^4 + 40 s^3 + 400 s^2 + 3200 s + 6400 = 0,
  // whose roots are -2.668, -3.675 +- 8.154 i and -29.98: the error decays at least as
  // exp(-2.668 t) once the fast modes have died out. The peak may pass |e_0| by what a
  // thrust-direction error of k_x |e_0| / (m g) = 0.2 rad held for the attitude loop's 2 / w_R =
  // 0.1 s adds: (1/2) k_x |e_0| / m (0.1 s)^2 = 9.8 mm.
  const double slowest = 2.668;  // 1/s
  const double peak_bound = e0.norm() + 0.5 * g.k_x_N_per_m * e0.norm() * 0.01;
  double peak = 0.0, at_1s = 0.0, at_2s = 0.0, at_3s = 0.0, after_5s = 0.0;
  for (int k = 0; k <= 8000; ++k) {
    const double t = k * dt;
    const double e = (x.p_W_m - circle.d(0, t)).norm();
    peak = std::max(peak, e);
    if (k == 1000) at_1s = e;
    if (k == 2000) at_2s = e;
    if (k == 3000) at_3s = e;
    if (t >= 5.0) after_5s = std::max(after_5s, e);
    GeometricReference<double> r{};
    const Vec3 w_d = flat_rate(circle, t);
    const Vec3 w_d_dot = (flat_rate(circle, t + 1e-4) - flat_rate(circle, t - 1e-4)) / 2e-4;
    for (int i = 0; i < 3; ++i) {
      r.p_W_m[i] = circle.d(0, t)[i];
      r.v_W_m_s[i] = circle.d(1, t)[i];
      r.a_W_m_s2[i] = circle.d(2, t)[i];
      r.w_d_rad_s[i] = w_d[i];
      r.w_d_dot_rad_s2[i] = w_d_dot[i];
    }
    const Flat s = flat(x.p_W_m, x.v_W_m_s, x.q_WB, x.w_B_rad_s);
    const GeometricLawOutput<double> o = geometric_law(c, s.x, r, kNoForce);
    const Vec4 F(o.rotor_forces_N[0], o.rotor_forces_N[1], o.rotor_forces_N[2],
                 o.rotor_forces_N[3]);
    x = plant.rk4_step(x, plant.saturate(F), dt);
  }
  RecordProperty("peak_error_m", std::to_string(peak));
  RecordProperty("error_after_5s_m", std::to_string(after_5s));
  std::printf("circle: |e0| %.4f m, peak %.4f m, 1 s %.5f m, 2 s %.6f m, 3 s %.3g m, after 5 s %.3g m\n",
              e0.norm(), peak, at_1s, at_2s, at_3s, after_5s);
  EXPECT_LE(peak, peak_bound);
  // Exponential decay at the slowest pole's rate, second by second.
  EXPECT_LT(at_2s, at_1s * std::exp(-slowest * 1.0));
  EXPECT_LT(at_3s, at_2s * std::exp(-slowest * 1.0));
  // After 5 s the decay leaves e(1 s) exp(-2.668 x 4) = 0.3 um; the 1 ms sample and hold of the
  // control adds a residue (the reference moves 1.6 mm per period) that this bound allows 30
  // times that: below 0.01 mm.
  EXPECT_LT(after_5s, 1e-5);
}

}  // namespace
}  // namespace quadforce
