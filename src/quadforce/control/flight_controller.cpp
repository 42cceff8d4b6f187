#include "quadforce/control/flight_controller.hpp"

namespace quadforce {

FlightControllerCoefficients<double> flight_controller_coefficients(
    const FlightControllerGains& gains, const FlightControllerModel& model) {
  FlightControllerCoefficients<double> c;
  c.mass_kg = model.mass_kg;
  c.gravity_m_s2 = model.gravity_m_s2;
  const RotorMixer mixer(model.arm_length_m, model.yaw_moment_coefficient_m);
  const Mat4& C_R = mixer.rotor_matrix();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) c.rotor_matrix_columns[j][i] = C_R(i, j);
  }
  // A Pid precomputes its integral bound: take its numbers.
  c.altitude = Pid(gains.altitude, gains.derivative, false).coefficients();
  c.roll = Pid(gains.roll, gains.derivative, false).coefficients();
  c.pitch = Pid(gains.pitch, gains.derivative, false).coefficients();
  c.yaw = Pid(gains.yaw, gains.derivative, true).coefficients();
  return c;
}

}  // namespace quadforce
