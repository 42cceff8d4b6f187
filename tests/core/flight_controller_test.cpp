// The inner loop: gravity and tilt compensation (eq. 4) through the mixer (eq. 1-2).
#include <gtest/gtest.h>

#include <cmath>

#include "quadforce/control/flight_controller.hpp"

namespace quadforce {
namespace {

FlightControllerGains table2() {
  FlightControllerGains g;
  g.altitude = PidGains{30.0, 0.1, 30.0};
  g.roll = PidGains{10.0, 0.0, 4.0};
  g.pitch = PidGains{10.0, 0.0, 4.0};
  g.yaw = PidGains{20.0, 0.0, 4.0};
  return g;
}

TEST(FlightController, AtTheReferenceEachRotorCarriesAQuarterOfTheWeight) {
  FlightController c(table2(), FlightControllerModel{});
  FlightMeasurement m;
  m.z_m = 5.0;
  const FlightCommand cmd = c.update(FlightReference{5.0, 0.0, 0.0, 0.0}, m, 0.001);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(cmd.rotor_forces_N[i], 9.81 / 4.0, 1e-12);
  EXPECT_NEAR(cmd.U[0], 9.81, 1e-12);
}

TEST(FlightController, TiltCompensationKeepsTheVerticalThrust) {
  FlightControllerGains g = table2();
  g.roll = g.pitch = PidGains{};  // isolate eq. (4)
  FlightController c(g, FlightControllerModel{});
  FlightMeasurement m;
  m.z_m = 5.0;
  m.euler.roll_rad = 0.2;
  m.euler.pitch_rad = -0.1;
  // What the simulator hands over: R_WB(2,2) of that attitude.
  m.cos_roll_cos_pitch = quaternion_from_euler(m.euler).toRotationMatrix()(2, 2);
  const FlightCommand cmd = c.update(FlightReference{5.0, 0.0, 0.0, 0.0}, m, 0.001);
  EXPECT_NEAR(cmd.U[0] * std::cos(0.2) * std::cos(-0.1), 9.81, 1e-12);
}

TEST(FlightController, AltitudeErrorAddsMassTimesTheAltitudePid) {
  FlightControllerGains g = table2();
  g.altitude = PidGains{20.0, 0.0, 8.0};
  FlightControllerModel model;
  model.mass_kg = 2.0;
  FlightController c(g, model);
  FlightMeasurement m;
  m.z_m = 4.9;
  m.z_rate_m_s = 0.5;
  const FlightCommand cmd = c.update(FlightReference{5.0, 0.0, 0.0, 0.0}, m, 0.001);
  EXPECT_NEAR(cmd.u_z_m_s2, 20.0 * 0.1 - 8.0 * 0.5, 1e-12);
  EXPECT_NEAR(cmd.U[0], 2.0 * (cmd.u_z_m_s2 + 9.81), 1e-12);
}

}  // namespace
}  // namespace quadforce
