// Parameters of the plus-configuration quadrotor and its rotor (actuator) model.
#pragma once

#include <limits>

#include "quadforce/model/math.hpp"

namespace quadforce {

/// Rotor indices in every 4-vector of rotor forces: the order of eq. (2), [F_F, F_B, F_R, F_L].
enum RotorIndex : int { kFront = 0, kBack = 1, kRight = 2, kLeft = 3 };

/// First-order motor model and thrust limits, applied to every rotor alike.
struct RotorParams {
  /// Lower and upper bound on each rotor's thrust (N). Infinite bounds mean an ideal actuator
  /// that can also push downward (the paper's assumption).
  double thrust_min_N = -std::numeric_limits<double>::infinity();
  double thrust_max_N = std::numeric_limits<double>::infinity();
  /// Time constant (s) of the first-order lag from commanded to produced thrust; 0 = no lag.
  double time_constant_s = 0.0;
};

/// Rigid-body and geometric parameters. Defaults: the paper's m and l; inertia and C scaled
/// from Luukkonen (2011), see docs/scenario-format.md.
struct VehicleParams {
  double mass_kg = 1.0;
  /// Distance from the centre of gravity to each rotor (m), l in eq. (2).
  double arm_length_m = 0.25;
  /// Principal moments of inertia about body x, y, z (kg m^2).
  Vec3 inertia_kg_m2{0.0128, 0.0128, 0.0232};
  /// Reaction (drag) torque per unit thrust about body z (N m / N = m), C in eq. (2).
  double yaw_moment_coefficient_m = 0.0383;
  /// Contact (tool) point in the body frame (m); the paper's contact is at the centre.
  Vec3 tool_offset_B_m = Vec3::Zero();
  RotorParams rotor;
};

/// The rotor matrix C_R of eq. (1)-(2) and its inverse, the wrench each rotor set produces.
///
/// Rotor positions in body frame: Front (+l,0,0), Back (-l,0,0), Right (0,-l,0), Left (0,+l,0).
/// Thrust acts along +z_B, so rotor i at (x_i, y_i) gives torque (y_i F_i, -x_i F_i) about x_B, y_B.
/// Front and Back rotors react with -C F_i about z_B, Right and Left with +C F_i. Then
///   u_T = sum F_i,  u_phi = l (F_L - F_R),  u_theta = l (F_B - F_F),
///   u_psi = C (F_R + F_L - F_F - F_B),
/// which is exactly the inverse of eq. (2).
class RotorMixer {
 public:
  RotorMixer(double arm_length_m, double yaw_moment_coefficient_m);

  /// Rotor forces [F_F, F_B, F_R, F_L] (N) for U = [u_T (N), u_phi, u_theta, u_psi (N m)].
  Vec4 rotor_forces(const Vec4& U) const { return C_R_ * U; }
  /// U = [total thrust (N), roll, pitch, yaw torque about body x, y, z (N m)] of rotor forces.
  Vec4 wrench(const Vec4& rotor_forces_N) const { return allocation_ * rotor_forces_N; }

  const Mat4& rotor_matrix() const { return C_R_; }
  const Mat4& allocation_matrix() const { return allocation_; }

 private:
  Mat4 C_R_;         // eq. (2)
  Mat4 allocation_;  // the physical map, inverse of C_R_
};

}  // namespace quadforce
