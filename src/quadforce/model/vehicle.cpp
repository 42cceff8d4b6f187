#include "quadforce/model/vehicle.hpp"

namespace quadforce {

RotorMixer::RotorMixer(double arm_length_m, double yaw_moment_coefficient_m) {
  const double l = arm_length_m;
  const double C = yaw_moment_coefficient_m;
  // Rows F_F, F_B, F_R, F_L; columns u_T, u_phi, u_theta, u_psi (eq. 2).
  C_R_ << 0.25, 0.0, -1.0 / (2.0 * l), -1.0 / (4.0 * C),  //
      0.25, 0.0, 1.0 / (2.0 * l), -1.0 / (4.0 * C),       //
      0.25, -1.0 / (2.0 * l), 0.0, 1.0 / (4.0 * C),       //
      0.25, 1.0 / (2.0 * l), 0.0, 1.0 / (4.0 * C);
  // Columns F_F, F_B, F_R, F_L; built from rotor positions and spin directions, not by inverting
  // C_R, so that the round trip test compares two independent derivations.
  allocation_ << 1.0, 1.0, 1.0, 1.0,  //
      0.0, 0.0, -l, l,                //
      -l, l, 0.0, 0.0,                //
      -C, -C, C, C;
}

}  // namespace quadforce
