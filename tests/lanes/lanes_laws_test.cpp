// The controllers' laws and the tick's parts in SIMD lanes must give, lane by lane, the bits of
// the same law on one lane (T = double). Compiled here for the baseline instruction set (two
// SSE2 registers per Lanes4), which is what a CPU without AVX2 runs; the simulator's batch
// tests cover the AVX2 copy on this machine.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>

#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/lanes/lanes4.hpp"
#include "quadforce/sim/envelope.hpp"
#include "quadforce/sim/metrics.hpp"
#include "quadforce/sim/references.hpp"
#include "quadforce/sim/sensors.hpp"
#include "quadforce/model/plant_rates.hpp"
#include "quadforce/model/plant.hpp"

namespace quadforce {
namespace {

constexpr std::size_t kLanes = kLaneCount;

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

/// Lane i of a Lanes4 equals the scalar's bits; `what` names the quantity.
void expect_lane(const Lanes4& lanes, std::size_t i, double scalar, const std::string& what) {
  EXPECT_EQ(bits(lanes[i]), bits(scalar)) << what << ", lane " << i;
}

template <template <class> class S>
S<Lanes4> lanes_of(const std::array<S<double>, kLanes>& scalars) {
  std::array<const S<double>*, kLanes> p;
  for (std::size_t i = 0; i < kLanes; ++i) p[i] = &scalars[i];
  return gather_lanes<S>(p);
}

/// A signal that differs per lane and moves over time (deterministic).
double wave(std::size_t lane, int step, double scale, double offset) {
  return offset + scale * std::sin(0.013 * step + 0.7 * double(lane));
}

struct Case {
  const char* name;
  ForceControlMode mode;
  EngageMode engage;
  CorrectionSign sign;
  DerivativeSource derivative;
  HorizontalMode horizontal = HorizontalMode::kAttitude;
  ContactMoment contact_moment = ContactMoment::kIgnored;
};

TEST(LanesLaws, ClosedLoopLawInLanesGivesEachLanesBits) {
  const Case cases[] = {
      {"force_error on contact", ForceControlMode::kForceError, EngageMode::kOnContact,
       CorrectionSign::kRaiseOnDeficit, DerivativeSource::kError},
      {"literal sign at time", ForceControlMode::kForceError, EngageMode::kAtTime,
       CorrectionSign::kLiteralEpsilon, DerivativeSource::kMeasurement},
      {"force always", ForceControlMode::kForce, EngageMode::kAlways,
       CorrectionSign::kRaiseOnDeficit, DerivativeSource::kError},
      {"impedance reference", ForceControlMode::kImpedanceReference, EngageMode::kOnContact,
       CorrectionSign::kRaiseOnDeficit, DerivativeSource::kError},
      {"no force loop", ForceControlMode::kNone, EngageMode::kOnContact,
       CorrectionSign::kRaiseOnDeficit, DerivativeSource::kMeasurement},
      // Errors up to 3 m: the tilt limit clips in some lanes at some steps, and the integral
      // meets its bound in others.
      {"position loop", ForceControlMode::kForceError, EngageMode::kOnContact,
       CorrectionSign::kRaiseOnDeficit, DerivativeSource::kError, HorizontalMode::kPosition},
      // Per lane another tool, surface normal and attitude.
      {"contact moment compensated", ForceControlMode::kForceError, EngageMode::kOnContact,
       CorrectionSign::kRaiseOnDeficit, DerivativeSource::kError, HorizontalMode::kPosition,
       ContactMoment::kCompensated},
  };
  const double dt = 1e-3;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    std::array<ClosedLoopCoefficients<double>, kLanes> scalar_coefficients;
    ClosedLoopStructure structure;
    for (std::size_t i = 0; i < kLanes; ++i) {
      const double d = double(i);
      ForceControlParams f;
      f.mode = c.mode;
      f.engage = c.engage;
      f.correction_sign = c.sign;
      f.filter = {1.0 + 0.2 * d, 400.0 - 50.0 * d, 1000.0 + 10.0 * d};
      f.engage_threshold_N = 1.0 * d;  // lane 0 engages at any force
      f.engage_time_s = 0.5 + 0.4 * d;
      f.correction_min_m = -0.02 - 0.01 * d;
      f.correction_max_m = 0.004 + 0.003 * d;  // lanes hit their bounds at different times
      f.assumed_ceiling_height_m = 5.0 + 0.001 * d;
      f.assumed_stiffness_N_per_m = 1000.0 * (1.0 + d);
      FlightControllerGains g;
      g.derivative = c.derivative;
      g.altitude = {30.0 - d, 0.1 * d, 30.0, 0.05 + 0.1 * d};
      g.roll = {10.0, 0.5 * d, 4.0 + d};
      g.pitch = {10.0 + d, 0.0, 4.0};
      g.yaw = {20.0, 0.2, 4.0 - 0.5 * d};
      g.position.mode = c.horizontal;
      g.position.gains = {4.0 + d, 0.5 * d, 2.8, 0.2 + 0.3 * d};
      g.position.max_tilt_rad = 0.2 + 0.1 * d;
      g.contact_moment = c.contact_moment;
      FlightControllerModel m{1.0 + 0.1 * d, 9.81 - 0.01 * d, 0.25 + 0.01 * d, 0.0383};
      m.tool_offset_B_m[0] = 0.05 * d;
      m.tool_offset_B_m[1] = -0.02 * d;
      m.tool_offset_B_m[2] = 0.1;
      m.surface_normal_W[0] = i == 3 ? -1.0 : 0.0;  // lane 3 presses a wall
      m.surface_normal_W[2] = i == 3 ? 0.0 : -1.0;
      const ForceController force(f, dt);
      scalar_coefficients[i] = {force.coefficients(), flight_controller_coefficients(g, m),
                                position_loop_coefficients(g.position, m.gravity_m_s2),
                                contact_moment_coefficients(m)};
      structure = {force.structure(), g.derivative, g.position.mode, g.contact_moment};
    }
    const ClosedLoopCoefficients<Lanes4> lane_coefficients = lanes_of<ClosedLoopCoefficients>(
        scalar_coefficients);
    std::array<ClosedLoopMemory<double>, kLanes> scalar_memory{};
    ClosedLoopMemory<Lanes4> lane_memory{};

    for (int step = 0; step < 3000; ++step) {
      const double t = dt * step;
      std::array<FlightSignals<double>, kLanes> s;
      std::array<PositionSignals<double>, kLanes> p;
      std::array<double, kLanes> f_measured, f_desired;
      std::array<std::array<double, 4>, kLanes> q;  // a tilted attitude, not quite unit
      Lanes4 fl{}, fdl{};
      Lanes4 ql[4] = {};
      for (std::size_t i = 0; i < kLanes; ++i) {
        // The yaw reference sits near +pi and the yaw near -pi: the wrapped error leaves
        // [-pi, pi) in some lanes at some steps and takes the scalar path there.
        s[i] = {wave(i, step, 0.01, 5.0),      wave(i, step, 0.05, 0.0),
                wave(i, step, 0.04, 0.01),     3.0 + wave(i, step, 0.3, 0.0),
                wave(i, step + 17, 0.02, 4.99), wave(i, step, 0.1, 0.0),
                wave(i, step + 5, 0.02, 0.0),  wave(i, step + 9, 0.02, 0.0),
                -3.0 + wave(i, step + 3, 0.3, 0.0), wave(i, step, 0.3, 0.0),
                wave(i, step + 40, 0.2, 0.0),  wave(i, step + 80, 0.1, 0.0),
                0.99 + wave(i, step, 0.005, 0.0)};
        p[i] = {wave(i, step, 3.0, 0.5),       wave(i, step + 11, 2.0, -0.5),
                wave(i, step + 23, 0.5, 0.0),  wave(i, step + 31, 0.4, 0.1),
                wave(i, step + 7, 1.0, 0.0),   wave(i, step + 13, 0.8, 0.0),
                s[i].yaw_rad};
        f_measured[i] = std::max(0.0, wave(i, step, 6.0, 1.0));  // contact comes and goes
        f_desired[i] = 5.0 + double(i);
        fl[i] = f_measured[i];
        fdl[i] = f_desired[i];
        q[i] = {wave(i, step, 0.05, 0.0), wave(i, step + 3, 0.05, 0.0),
                wave(i, step + 9, 0.4, 0.0), 1.0 + wave(i, step, 1e-6, 0.0)};
        for (int j = 0; j < 4; ++j) ql[j][i] = q[i][static_cast<std::size_t>(j)];
      }
      const FlightSignals<Lanes4> sl = lanes_of<FlightSignals>(s);
      const PositionSignals<Lanes4> pl = lanes_of<PositionSignals>(p);
      const ClosedLoopOutput<Lanes4> o =
          closed_loop_law(lane_coefficients, structure, lane_memory, t, sl, pl, ql, fl, fdl, dt);
      for (std::size_t i = 0; i < kLanes; ++i) {
        const double qi[4] = {q[i][0], q[i][1], q[i][2], q[i][3]};
        const ClosedLoopOutput<double> e =
            closed_loop_law(scalar_coefficients[i], structure, scalar_memory[i], t, s[i], p[i],
                            qi, f_measured[i], f_desired[i], dt);
        ASSERT_EQ(o.force.engaged[i] != 0, e.force.engaged) << "step " << step << ", lane " << i;
        expect_lane(o.force.z_c_m, i, e.force.z_c_m, "z_c");
        expect_lane(o.force.z_cmd_m, i, e.force.z_cmd_m, "z_cmd");
        expect_lane(o.flight.u_z_m_s2, i, e.flight.u_z_m_s2, "u_z");
        for (int j = 0; j < 4; ++j) {
          expect_lane(o.flight.U[j], i, e.flight.U[j], "U");
          expect_lane(o.flight.rotor_forces_N[j], i, e.flight.rotor_forces_N[j], "rotor force");
        }
      }
      if (testing::Test::HasFailure()) FAIL() << "at step " << step;
    }
  }
}

TEST(LanesLaws, AttitudeThrustLimitsWrenchAndEnvelopeInLanes) {
  std::array<PlantModel, kLanes> models;
  std::array<PlantCoefficients<double>, kLanes> scalar;
  std::array<EnvelopeLimits<double>, kLanes> limits;
  for (std::size_t i = 0; i < kLanes; ++i) {
    PlantModel& m = models[i];
    m.vehicle.arm_length_m = 0.2 + 0.02 * double(i);
    m.vehicle.rotor.thrust_min_N = 0.5 * double(i);
    m.vehicle.rotor.thrust_max_N = 3.0 + 0.5 * double(i);
    scalar[i] = Plant(m).coefficients();
    limits[i] = {25.0 + double(i), 1.0 + 0.5 * double(i), 4.0, std::cos(0.6 + 0.1 * double(i))};
  }
  const PlantCoefficients<Lanes4> lanes = lanes_of<PlantCoefficients>(scalar);
  const EnvelopeLimits<Lanes4> lane_limits = lanes_of<EnvelopeLimits>(limits);

  for (int step = 0; step < 2000; ++step) {
    std::array<VehicleState, kLanes> x;
    Lanes4 q[4], p[3], v[3], w[3], F[4];
    for (std::size_t i = 0; i < kLanes; ++i) {
      // Attitudes all round the circle (yaw through +-pi), some far tilted; speeds and thrusts
      // that cross the bounds.
      x[i].q_WB = Quat(Eigen::AngleAxisd(wave(i, step, 3.5, 0.0), Vec3::UnitZ()) *
                       Eigen::AngleAxisd(wave(i, step + 50, 0.9, 0.0), Vec3::UnitY()) *
                       Eigen::AngleAxisd(wave(i, step + 20, 0.9, 0.0), Vec3::UnitX()));
      x[i].p_W_m = Vec3(wave(i, step, 3.0, 0.0), 0.1, wave(i, step, 1.0, 4.5));
      x[i].v_W_m_s = Vec3(wave(i, step + 7, 1.5, 0.0), 0.0, 0.2);
      x[i].w_B_rad_s = Vec3(wave(i, step, 1.0, 0.0), wave(i, step + 3, 1.0, 0.0), 0.5);
      x[i].rotor_thrust_N = Vec4(wave(i, step, 3.0, 2.0), 2.0, wave(i, step + 1, 4.0, 2.5), 1.0);
      if (step == 1000 && i == 2) x[i].v_W_m_s.x() = std::nan("");  // one lane not finite
      for (int j = 0; j < 4; ++j) q[j][i] = x[i].q_WB.coeffs()[j];
      for (int j = 0; j < 3; ++j) {
        p[j][i] = x[i].p_W_m[j];
        v[j][i] = x[i].v_W_m_s[j];
        w[j][i] = x[i].w_B_rad_s[j];
      }
      for (int j = 0; j < 4; ++j) F[j][i] = x[i].rotor_thrust_N[j];
    }
    const RotationEntries<Lanes4> R = rotation_entries(q[0], q[1], q[2], q[3]);
    const EulerAngles<Lanes4> e = euler_from_entries(R);
    const EulerRates<Lanes4> r = euler_rates_from_row(R.r20, R.r21, R.r22, w[0], w[1], w[2]);
    const Lanes4 unwrapped = wrap_angle(Lanes4(e.yaw_rad * 3.0));  // often out of range
    Lanes4 U[4], saturated[4];
    rotor_wrench(lanes, F, U);
    for (int j = 0; j < 4; ++j) saturated[j] = saturated_thrust(lanes, F[j]);
    const Mask<Lanes4> inside = episode::inside_envelope(
        lane_limits, episode::StateView<Lanes4>{p, v, q, w, F});
    for (std::size_t i = 0; i < kLanes; ++i) {
      const Mat3 R_WB = x[i].q_WB.toRotationMatrix();
      expect_lane(R.r00, i, R_WB(0, 0), "R00");
      expect_lane(R.r10, i, R_WB(1, 0), "R10");
      expect_lane(R.r20, i, R_WB(2, 0), "R20");
      expect_lane(R.r21, i, R_WB(2, 1), "R21");
      expect_lane(R.r22, i, R_WB(2, 2), "R22");
      const EulerZYX es = euler_from_rotation(R_WB);
      expect_lane(e.roll_rad, i, es.roll_rad, "roll");
      expect_lane(e.pitch_rad, i, es.pitch_rad, "pitch");
      expect_lane(e.yaw_rad, i, es.yaw_rad, "yaw");
      const Vec3 rs = euler_rates_from_body_rates(R_WB, x[i].w_B_rad_s);
      expect_lane(r.roll_rad_s, i, rs.x(), "roll rate");
      expect_lane(r.pitch_rad_s, i, rs.y(), "pitch rate");
      expect_lane(r.yaw_rad_s, i, rs.z(), "yaw rate");
      expect_lane(unwrapped, i, wrap_angle(es.yaw_rad * 3.0), "wrapped angle");
      const double one_F[4] = {F[0][i], F[1][i], F[2][i], F[3][i]};
      double one_U[4];
      rotor_wrench(scalar[i], one_F, one_U);
      // The lanes' product has the bits of Eigen's, the mixer's.
      const Plant plant(models[i]);
      const Vec4 mixer_U = plant.mixer().wrench(x[i].rotor_thrust_N);
      for (int j = 0; j < 4; ++j) {
        expect_lane(U[j], i, one_U[j], "U");
        EXPECT_EQ(bits(one_U[j]), bits(mixer_U[j])) << "U " << j << ", lane " << i;
        expect_lane(saturated[j], i, saturated_thrust(scalar[i], one_F[j]), "saturated thrust");
      }
      EXPECT_EQ(inside[i] != 0, bool(episode::inside_envelope(limits[i], episode::view_of(x[i]))))
          << "step " << step << ", lane " << i;
    }
    if (testing::Test::HasFailure()) FAIL() << "at step " << step;
  }
}

}  // namespace
}  // namespace quadforce
