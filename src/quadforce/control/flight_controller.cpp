#include "quadforce/control/flight_controller.hpp"

namespace quadforce {

FlightController::FlightController(const FlightControllerGains& gains,
                                   const FlightControllerModel& model)
    : derivative_(gains.derivative) {
  coefficients_.mass_kg = model.mass_kg;
  coefficients_.gravity_m_s2 = model.gravity_m_s2;
  const RotorMixer mixer(model.arm_length_m, model.yaw_moment_coefficient_m);
  const Mat4& C_R = mixer.rotor_matrix();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) coefficients_.rotor_matrix_columns[j][i] = C_R(i, j);
  }
  // A Pid precomputes its integral bound: take its numbers.
  coefficients_.altitude = Pid(gains.altitude, gains.derivative, false).coefficients();
  coefficients_.roll = Pid(gains.roll, gains.derivative, false).coefficients();
  coefficients_.pitch = Pid(gains.pitch, gains.derivative, false).coefficients();
  coefficients_.yaw = Pid(gains.yaw, gains.derivative, true).coefficients();
}

FlightCommand FlightController::update(const FlightReference& r, const FlightMeasurement& m,
                                       double dt_s) {
  const Vec3& rates = m.euler_rates_rad_s;
  const FlightSignals<double> s{r.z_m,           r.roll_rad,       r.pitch_rad,
                                r.yaw_rad,       m.z_m,            m.z_rate_m_s,
                                m.euler.roll_rad, m.euler.pitch_rad, m.euler.yaw_rad,
                                rates.x(),       rates.y(),        rates.z(),
                                m.cos_roll_cos_pitch};
  const FlightLawOutput<double> o = flight_control_law(coefficients_, derivative_, memory_, s,
                                                       dt_s);
  FlightCommand c;
  c.u_z_m_s2 = o.u_z_m_s2;
  c.U = Vec4(o.U[0], o.U[1], o.U[2], o.U[3]);
  c.rotor_forces_N =
      Vec4(o.rotor_forces_N[0], o.rotor_forces_N[1], o.rotor_forces_N[2], o.rotor_forces_N[3]);
  return c;
}

}  // namespace quadforce
