// The inner loop: gravity and tilt compensation (eq. 4) through the mixer (eq. 1-2), run by the
// paper's controller with the force loop off (mode none: z_cmd = z_ref).
#include <gtest/gtest.h>

#include <cmath>

#include "quadforce/control/paper_controller.hpp"

namespace quadforce {
namespace {

/// The paper's controller without a force loop: only the flight law of section 2 acts.
PaperController inner_loop(const FlightControllerGains& gains, const FlightControllerModel& m) {
  PaperControllerParams p;
  p.gains = gains;
  p.model = m;
  p.force_control.mode = ForceControlMode::kNone;
  return PaperController(p);
}

ControllerInput at_altitude(double z_m, double z_ref_m) {
  ControllerInput in;
  in.p_W_m[2] = z_m;
  in.z_ref_m = z_ref_m;
  return in;
}

TEST(FlightController, TheDefaultGainsAreThePapersTable2) {
  const FlightControllerGains g;
  EXPECT_EQ(g.altitude.kp, 30.0);
  EXPECT_EQ(g.altitude.ki, 0.1);
  EXPECT_EQ(g.altitude.kd, 30.0);
  EXPECT_EQ(g.roll.kp, 10.0);
  EXPECT_EQ(g.roll.kd, 4.0);
  EXPECT_EQ(g.yaw.kp, 20.0);
}

TEST(FlightController, AtTheReferenceEachRotorCarriesAQuarterOfTheWeight) {
  PaperController c = inner_loop(FlightControllerGains{}, FlightControllerModel{});
  ControllerOutput out;
  c.update(at_altitude(5.0, 5.0), 0.001, out);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(out.rotor_thrust_N[i], 9.81 / 4.0, 1e-12);
  EXPECT_NEAR(out.U[0], 9.81, 1e-12);
  EXPECT_EQ(out.z_cmd_m, 5.0);
  EXPECT_FALSE(out.force_control_engaged);
}

TEST(FlightController, TiltCompensationKeepsTheVerticalThrust) {
  FlightControllerGains g;
  g.roll = g.pitch = PidGains{0.0, 0.0, 0.0};  // isolate eq. (4)
  PaperController c = inner_loop(g, FlightControllerModel{});
  ControllerInput in = at_altitude(5.0, 5.0);
  in.roll_rad = 0.2;
  in.pitch_rad = -0.1;
  // What the simulator hands over: R_WB(2,2) of that attitude.
  in.cos_roll_cos_pitch = quaternion_from_euler({0.2, -0.1, 0.0}).toRotationMatrix()(2, 2);
  ControllerOutput out;
  c.update(in, 0.001, out);
  EXPECT_NEAR(out.U[0] * std::cos(0.2) * std::cos(-0.1), 9.81, 1e-12);
}

TEST(FlightController, AltitudeErrorAddsMassTimesTheAltitudePid) {
  FlightControllerGains g;
  g.altitude = PidGains{20.0, 0.0, 8.0};
  FlightControllerModel model;
  model.mass_kg = 2.0;
  PaperController c = inner_loop(g, model);
  ControllerInput in = at_altitude(4.9, 5.0);
  in.v_W_m_s[2] = 0.5;
  ControllerOutput out;
  c.update(in, 0.001, out);
  const double u_z = 20.0 * 0.1 - 8.0 * 0.5;  // eq. (5) at the first update: no reference rate
  EXPECT_NEAR(out.U[0], 2.0 * (u_z + 9.81), 1e-12);
}

}  // namespace
}  // namespace quadforce
