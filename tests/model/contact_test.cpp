// The surface: a unilateral spring-damper on the tool point against a plane (point, normal).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "quadforce/lanes/lanes4.hpp"
#include "quadforce/model/surface.hpp"

namespace quadforce {
namespace {

/// The paper's ceiling at 5 m: normal (0, 0, -1).
SurfaceParams ceiling(double k, double c) {
  SurfaceParams p;
  p.point_W_m = Vec3(0.0, 0.0, 5.0);
  p.normal_W = Vec3(0.0, 0.0, -1.0);
  p.stiffness_N_per_m = k;
  p.damping_N_s_per_m = c;
  return p;
}

/// A plane through `point` with unit normal `normal`.
SurfaceParams plane(const Vec3& point, const Vec3& normal, double k, double c) {
  SurfaceParams p = ceiling(k, c);
  p.point_W_m = point;
  p.normal_W = normal;
  return p;
}

ContactState at(const SurfaceParams& s, const Vec3& p_W, const Vec3& v_W = Vec3::Zero(),
                const Quat& q = Quat::Identity(), const Vec3& w_B = Vec3::Zero(),
                const Vec3& tool_B = Vec3::Zero()) {
  return contact_state(s, tool_B, p_W, v_W, q, w_B);
}

TEST(Contact, ForceIsStiffnessTimesPenetration) {
  const SurfaceParams p = ceiling(1000.0, 0.0);
  for (double depth : {1e-6, 1e-3, 5e-3, 0.02}) {
    const ContactState c = at(p, Vec3(0, 0, 5.0 + depth));
    EXPECT_NEAR(c.normal_force_N, 1000.0 * depth, 1e-9);
    EXPECT_DOUBLE_EQ(c.force_W_N.z(), -c.normal_force_N);  // pushes the vehicle down
    EXPECT_EQ(c.force_W_N.x(), 0.0);
    EXPECT_EQ(c.force_W_N.y(), 0.0);
    EXPECT_NEAR(c.penetration_m, depth, 1e-12);
  }
}

TEST(Contact, NoForceBelowTheCeiling) {
  const ContactState c = at(ceiling(1000.0, 50.0), Vec3(0, 0, 4.999), Vec3(0, 0, 3.0));
  EXPECT_EQ(c.normal_force_N, 0.0);
  EXPECT_EQ(c.force_W_N, Vec3::Zero());
  EXPECT_NEAR(c.penetration_m, -0.001, 1e-12);
}

TEST(Contact, DampingNeverMakesTheCeilingPull) {
  // Leaving fast while slightly inside: k d + c d_dot < 0, but the ceiling cannot pull.
  const ContactState leaving = at(ceiling(1000.0, 100.0), Vec3(0, 0, 5.001), Vec3(0, 0, -1.0));
  EXPECT_EQ(leaving.normal_force_N, 0.0);
  EXPECT_EQ(leaving.force_W_N, Vec3::Zero());
  const ContactState entering = at(ceiling(1000.0, 100.0), Vec3(0, 0, 5.001), Vec3(0, 0, 0.1));
  EXPECT_NEAR(entering.normal_force_N, 1.0 + 10.0, 1e-9);
}

TEST(Contact, ToolOffsetMovesTheContactPointAndCreatesATorque) {
  const SurfaceParams p = ceiling(1000.0, 0.0);
  // Tool 0.1 m above the centre and 0.05 m forward: touches when z + 0.1 > 5.
  const Vec3 tool(0.05, 0.0, 0.1);
  const ContactState c = at(p, Vec3(0, 0, 4.902), Vec3::Zero(), Quat::Identity(), Vec3::Zero(),
                            tool);
  EXPECT_NEAR(c.normal_force_N, 2.0, 1e-9);
  // r x F with r = (0.05, 0, 0.1), F = (0, 0, -2): torque y = -(0.05 * -2) = +0.1 (nose down).
  EXPECT_NEAR(c.torque_B_Nm.y(), 0.1, 1e-12);
}

TEST(Contact, YawFrictionOpposesTheYawRateAndIsSmoothThroughZero) {
  SurfaceParams p = ceiling(1000.0, 0.0);
  p.yaw_friction_coefficient_m = 0.02;
  p.yaw_friction_rate_scale_rad_s = 0.1;
  const auto torque_z = [&](double r) {
    return at(p, Vec3(0, 0, 5.005), Vec3::Zero(), Quat::Identity(), Vec3(0, 0, r))
        .torque_B_Nm.z();
  };
  const double f_n = 5.0;
  EXPECT_NEAR(torque_z(2.0), -0.02 * f_n * std::tanh(20.0), 1e-12);
  EXPECT_NEAR(torque_z(-2.0), 0.02 * f_n * std::tanh(20.0), 1e-12);
  EXPECT_EQ(torque_z(0.0), 0.0);
  EXPECT_NEAR(torque_z(1e-4), -0.02 * f_n * 1e-3, 1e-8);  // linear near zero, no jump
}

TEST(Contact, AWallPushesAlongItsNormalWithStiffnessTimesPenetrationAndNeverPulls) {
  // A wall at x = 1 m facing -x (the vehicle flies at x < 1).
  const SurfaceParams wall = plane(Vec3(1.0, 0.0, 0.0), Vec3(-1.0, 0.0, 0.0), 800.0, 40.0);
  for (double depth : {1e-4, 2e-3, 0.01}) {
    // Height and lateral position do not matter; only x does.
    const ContactState c = at(wall, Vec3(1.0 + depth, -3.0, 7.0));
    EXPECT_NEAR(c.penetration_m, depth, 1e-12);
    EXPECT_NEAR(c.normal_force_N, 800.0 * depth, 1e-9);
    EXPECT_NEAR(c.force_W_N.x(), -800.0 * depth, 1e-9);  // pushes the vehicle back along -x
    EXPECT_EQ(c.force_W_N.y(), 0.0);
    EXPECT_EQ(c.force_W_N.z(), 0.0);
    EXPECT_EQ(c.force_tangential_W_N, Vec3::Zero());  // no friction along the wall (yet)
    EXPECT_EQ(c.torque_B_Nm, Vec3::Zero());           // the tool is at the centre of gravity
  }
  // Moving into the wall adds c d_dot; moving out fast the spring-damper would pull: it does not.
  EXPECT_NEAR(at(wall, Vec3(1.001, 0, 0), Vec3(0.5, 0, 0)).normal_force_N, 0.8 + 20.0, 1e-9);
  const ContactState leaving = at(wall, Vec3(1.001, 0, 0), Vec3(-0.5, 0, 0));
  EXPECT_EQ(leaving.normal_force_N, 0.0);
  EXPECT_EQ(leaving.force_W_N, Vec3::Zero());
  // In front of the wall, nothing, whatever the speed.
  const ContactState free = at(wall, Vec3(0.999, 0, 0), Vec3(3.0, 0, 0));
  EXPECT_EQ(free.normal_force_N, 0.0);
  EXPECT_NEAR(free.penetration_m, -0.001, 1e-12);
}

TEST(Contact, AnInclinedPlanePushesAlongItsNormal) {
  // A ceiling tilted by 0.4 rad about y, through (0.2, 0, 3).
  const Vec3 n(std::sin(0.4), 0.0, -std::cos(0.4));
  const Vec3 point(0.2, 0.0, 3.0);
  const SurfaceParams s = plane(point, n, 1500.0, 0.0);
  const double depth = 0.004;
  // A point 4 mm beyond the plane along -n, and moved along the plane (which changes nothing).
  const Vec3 along = n.cross(Vec3::UnitY()).normalized();
  const Vec3 p = point - depth * n + 0.3 * along;
  const ContactState c = at(s, p);
  EXPECT_NEAR(c.penetration_m, depth, 1e-12);
  EXPECT_NEAR(c.normal_force_N, 1500.0 * depth, 1e-9);
  EXPECT_LT((c.force_W_N - c.normal_force_N * n).norm(), 1e-12);
  EXPECT_LT(c.force_W_N.cross(n).norm(), 1e-12);  // parallel to the normal
  EXPECT_GT(c.force_W_N.dot(n), 0.0);             // and pointing out of the surface
}

/// A rotation taking the ceiling's normal elsewhere.
Quat some_rotation() {
  return Quat(Eigen::AngleAxisd(0.7, Vec3(0.3, -0.5, 0.8).normalized()));
}

TEST(Contact, TheSameSurfaceByDistanceOrRotatedGivesTheSameOrTheRotatedForce) {
  SurfaceParams s = ceiling(1200.0, 30.0);
  s.yaw_friction_coefficient_m = 0.02;
  const Vec3 tool(0.04, -0.03, 0.08);
  const Quat q(Eigen::AngleAxisd(0.3, Vec3(0.2, 0.1, 1.0).normalized()));
  const Vec3 p(0.1, 0.2, 4.93), v(0.01, -0.02, 0.05), w(0.1, -0.2, 0.6);
  const ContactState c = at(s, p, v, q, w, tool);
  ASSERT_GT(c.normal_force_N, 1.0);

  // Any point of the plane describes it: the nearest to the origin (-distance * normal) or
  // one far along it.
  SurfaceParams by_distance = s;
  by_distance.point_W_m = -s.distance_m() * s.normal_W;
  EXPECT_EQ(s.distance_m(), 5.0);
  SurfaceParams elsewhere = s;
  elsewhere.point_W_m = Vec3(-40.0, 25.0, 5.0);
  for (const SurfaceParams& same : {by_distance, elsewhere}) {
    const ContactState d = at(same, p, v, q, w, tool);
    EXPECT_NEAR(d.normal_force_N, c.normal_force_N, 1e-12);
    EXPECT_LT((d.force_W_N - c.force_W_N).norm(), 1e-12);
    EXPECT_LT((d.torque_B_Nm - c.torque_B_Nm).norm(), 1e-12);
  }

  // Rotate the whole scene (the plane and the vehicle's position, velocity and attitude) about
  // the origin: the force rotates with it, and the body-frame torque is the same.
  const Quat Q = some_rotation();
  SurfaceParams rotated = s;
  rotated.normal_W = Q * s.normal_W;
  rotated.point_W_m = Q * s.point_W_m;
  const ContactState r = at(rotated, Q * p, Q * v, Q * q, w, tool);
  EXPECT_NEAR(r.penetration_m, c.penetration_m, 1e-12);
  EXPECT_NEAR(r.normal_force_N, c.normal_force_N, 1e-10);
  EXPECT_LT((r.force_W_N - Q * c.force_W_N).norm(), 1e-10);
  EXPECT_LT((r.torque_B_Nm - c.torque_B_Nm).norm(), 1e-10);
  EXPECT_GT(c.torque_B_Nm.norm(), 1e-3);  // lever and spin friction are both live
}

/// The ceiling's law before the surface was general (tool at the centre of gravity): height,
/// vertical speed, yaw friction about z_W.
ContactWrench<double> old_ceiling_at_cg(const SurfaceParams& s, const Vec3& p, const Vec3& v,
                                        const Vec3& z_W_in_B, const Vec3& w) {
  const double height_m = s.point_W_m.z();
  ContactWrench<double> out{};
  out.penetration_m = p.z() - height_m;
  if (!(out.penetration_m > 0.0 && s.stiffness_N_per_m > 0.0)) return out;
  out.normal_force_N =
      std::max(0.0, s.stiffness_N_per_m * out.penetration_m + s.damping_N_s_per_m * v.z());
  out.force_normal_W_N[2] = -out.normal_force_N;
  if (s.yaw_friction_coefficient_m > 0.0) {
    const double yaw_rate_W = (z_W_in_B.x() * w.x() + z_W_in_B.y() * w.y()) + z_W_in_B.z() * w.z();
    const double tau = -s.yaw_friction_coefficient_m * out.normal_force_N *
                       std::tanh(yaw_rate_W / s.yaw_friction_rate_scale_rad_s);
    for (int i = 0; i < 3; ++i) out.torque_B_Nm[i] = z_W_in_B[i] * tau;
  }
  return out;
}

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

TEST(Contact, TheCeilingGivesTheBitsOfTheOldCeilingLaw) {
  SurfaceParams s = ceiling(1000.0, 76.3672);
  s.yaw_friction_coefficient_m = 0.02;
  int touching = 0;
  for (int i = 0; i < 200; ++i) {
    const Quat q(Eigen::AngleAxisd(0.031 * i, Vec3::UnitZ()) *
                 Eigen::AngleAxisd(0.002 * (i % 7) - 0.006, Vec3::UnitX()));
    const Vec3 p(0.001 * i, -0.002 * i, 4.99 + 1e-4 * i);
    const Vec3 v(0.0, 0.01, 0.05 * std::sin(0.3 * i));
    const Vec3 w(0.01 * (i % 3), -0.02, 0.4 * std::cos(0.2 * i));
    const Vec3 z_W_in_B = rotation_of(q).row(2).transpose();
    const ContactWrench<double> expected = old_ceiling_at_cg(s, p, v, z_W_in_B, w);
    const double pa[3] = {p.x(), p.y(), p.z()}, va[3] = {v.x(), v.y(), v.z()};
    const double qa[4] = {q.x(), q.y(), q.z(), q.w()};
    const double za[3] = {z_W_in_B.x(), z_W_in_B.y(), z_W_in_B.z()};
    const double wa[3] = {w.x(), w.y(), w.z()};
    // The vertical-normal branch gives the old bits; the general one the same values (its sums
    // of products with the zero components may differ in the sign of a zero).
    const SurfaceCoefficients<double> k = coefficients_of(s);
    ASSERT_TRUE(is_linear_ceiling(k));
    const ContactWrench<double> got = contact_wrench<true>(k, ToolOffset{}, pa, va, qa, za, wa);
    const ContactWrench<double> general =
        contact_wrench<false>(k, ToolOffset{}, pa, va, qa, za, wa);
    EXPECT_EQ(bits(got.penetration_m), bits(expected.penetration_m)) << i;
    EXPECT_EQ(bits(got.normal_force_N), bits(expected.normal_force_N)) << i;
    EXPECT_EQ(bits(got.force_normal_W_N[2]), bits(-expected.normal_force_N)) << i;
    EXPECT_EQ(general.penetration_m, expected.penetration_m) << i;
    EXPECT_EQ(general.normal_force_N, expected.normal_force_N) << i;
    for (int j = 0; j < 3; ++j) {
      // The zero components are -0, which adds to any number without changing its bits.
      if (j < 2) {
        EXPECT_EQ(bits(got.force_normal_W_N[j]), bits(-0.0)) << i;
      }
      EXPECT_EQ(bits(got.torque_B_Nm[j]), bits(expected.torque_B_Nm[j])) << i << ", " << j;
      EXPECT_EQ(general.force_normal_W_N[j], got.force_normal_W_N[j]) << i << ", " << j;
      EXPECT_EQ(general.torque_B_Nm[j], expected.torque_B_Nm[j]) << i << ", " << j;
    }
    if (expected.normal_force_N > 0.0) ++touching;
  }
  EXPECT_GT(touching, 50);
  EXPECT_LT(touching, 150);
}

/// The ceiling with Hunt and Crossley's law: k (N/m^n), n, alpha (s/m).
SurfaceParams hunt_crossley(double k, double n, double alpha) {
  SurfaceParams p = ceiling(k, 0.0);
  p.normal_law = NormalLaw::kHuntCrossley;
  p.hunt_crossley_exponent = n;
  p.hunt_crossley_damping_s_per_m = alpha;
  return p;
}

TEST(Contact, HuntCrossleyForceIsKTimesDepthToTheNTimesOnePlusThreeHalvesAlphaRate) {
  const double k = 2.0e5, n = 1.5, alpha = 0.8;
  const SurfaceParams p = hunt_crossley(k, n, alpha);
  for (const double depth : {1e-4, 2e-3, 1e-2}) {
    for (const double rate : {-0.3, 0.0, 0.05, 0.4}) {
      const ContactState c = at(p, Vec3(0, 0, 5.0 + depth), Vec3(0, 0, rate));
      // The depth as the law sees it (5 + d - 5 carries ulp(5) = 9e-16 m of round-off).
      EXPECT_NEAR(c.penetration_m, depth, 1e-15);
      const double want = k * std::pow(c.penetration_m, n) * (1.0 + 1.5 * alpha * rate);
      EXPECT_NEAR(c.normal_force_N, want, 1e-14 * want) << depth << " m, " << rate << " m/s";
      EXPECT_DOUBLE_EQ(c.force_W_N.z(), -c.normal_force_N);
    }
  }
  // At touch-down the force starts from zero whatever the speed (a linear damper jumps to c v).
  EXPECT_LT(at(p, Vec3(0, 0, 5.0 + 1e-9), Vec3(0, 0, 2.0)).normal_force_N, 1e-7);
  // Leaving faster than 2 / (3 alpha) it would pull: clipped at 0.
  EXPECT_EQ(at(p, Vec3(0, 0, 5.0 + 1e-3), Vec3(0, 0, -1.0)).normal_force_N, 0.0);
  // n = 1 without damping is the linear spring.
  EXPECT_NEAR(at(hunt_crossley(1000.0, 1.0, 0.0), Vec3(0, 0, 5.004)).normal_force_N, 4.0, 1e-12);
}

TEST(Contact, HuntCrossleyAndLinearLanesGiveEachLanesOwnForce) {
  // One group: lanes 0 and 2 Hunt-Crossley, 1 and 3 linear, lane 3 out of contact.
  const SurfaceParams params[4] = {hunt_crossley(3.0e4, 1.5, 0.5), ceiling(1000.0, 20.0),
                                   hunt_crossley(5.0e3, 1.2, 0.0), ceiling(800.0, 0.0)};
  const double z[4] = {5.004, 5.003, 5.01, 4.99}, vz[4] = {0.1, -0.02, 0.3, 0.5};
  SurfaceCoefficients<Lanes4> lanes{};
  double p[3][4] = {}, v[3][4] = {};
  for (std::size_t i = 0; i < 4; ++i) {
    scatter_lane<SurfaceCoefficients>(lanes, i, coefficients_of(params[i]));
    p[2][i] = z[i];
    v[2][i] = vz[i];
  }
  const auto lanes_of = [](const double (&x)[4]) { return Lanes4{x[0], x[1], x[2], x[3]}; };
  const Lanes4 pw[3] = {lanes_of(p[0]), lanes_of(p[1]), lanes_of(p[2])};
  const Lanes4 vw[3] = {lanes_of(v[0]), lanes_of(v[1]), lanes_of(v[2])};
  const Lanes4 q[4] = {Lanes4{}, Lanes4{}, Lanes4{}, broadcast<Lanes4>(1.0)};
  const Lanes4 zb[3] = {Lanes4{}, Lanes4{}, broadcast<Lanes4>(1.0)};
  const Lanes4 w[3] = {};
  // Not one linear ceiling in every lane: the general branch (the ceiling branch is the
  // linear law's alone).
  ASSERT_FALSE(is_linear_ceiling(lanes));
  const ContactWrench<Lanes4> f = contact_wrench<false>(lanes, ToolOffset{}, pw, vw, q, zb, w);
  for (std::size_t i = 0; i < 4; ++i) {
    const ContactState one = at(params[i], Vec3(0, 0, z[i]), Vec3(0, 0, vz[i]));
    EXPECT_EQ(std::bit_cast<std::uint64_t>(lane_value(f.normal_force_N, i)),
              std::bit_cast<std::uint64_t>(one.normal_force_N)) << "lane " << i;
  }
  EXPECT_GT(lane_value(f.normal_force_N, 0), 0.0);
  EXPECT_EQ(lane_value(f.normal_force_N, 3), 0.0);
}

}  // namespace
}  // namespace quadforce
