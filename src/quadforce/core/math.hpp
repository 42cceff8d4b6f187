// Linear-algebra aliases and the frame/angle conventions used everywhere in quadforce.
//
// Conventions (written once, followed everywhere; see docs/conventions.md):
//  - World frame W: z up, gravity along -z_W.
//  - Body frame B: origin at the centre of gravity, x forward (toward the Front rotor), y left,
//    z up (along the rotor thrust).
//  - q_WB rotates body-frame vectors into the world frame: v_W = q_WB * v_B.
//  - Euler angles are Z-Y-X (yaw psi about z_W, then pitch theta, then roll phi):
//    R_WB = Rz(psi) Ry(theta) Rx(phi). With y left, positive pitch is nose down and positive
//    roll lowers the right side.
//  - SI units: m, s, kg, N, N m, rad.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace quadforce {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Quat = Eigen::Quaterniond;

inline constexpr double kPi = 3.14159265358979323846;

/// Roll, pitch, yaw (rad) of a Z-Y-X Euler decomposition.
struct EulerZYX {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

/// wrap_angle for an angle outside [-pi, pi).
double wrap_angle_out_of_range(double angle_rad);

/// Wraps an angle (rad) into [-pi, pi). Inline for the usual case, already in range.
inline double wrap_angle(double angle_rad) {
  if (angle_rad >= -kPi && angle_rad < kPi) return angle_rad;
  return wrap_angle_out_of_range(angle_rad);
}

/// Z-Y-X Euler angles of a rotation; yaw in [-pi, pi]. Inline: it reads 5 of the 9 entries.
inline EulerZYX euler_from_rotation(const Mat3& R_WB) {
  EulerZYX e;
  e.roll_rad = std::atan2(R_WB(2, 1), R_WB(2, 2));
  e.pitch_rad = std::asin(std::clamp(-R_WB(2, 0), -1.0, 1.0));
  e.yaw_rad = std::atan2(R_WB(1, 0), R_WB(0, 0));
  return e;
}

/// Unit quaternion q_WB of the Z-Y-X Euler angles.
Quat quaternion_from_euler(const EulerZYX& euler);

/// Z-Y-X Euler-angle rates (rad/s) from body rates w_B (rad/s) at attitude R_WB, read from
/// the matrix without trigonometry. Singular at pitch = +-pi/2; the simulation envelope stops
/// a run long before that.
inline Vec3 euler_rates_from_body_rates(const Mat3& R_WB, const Vec3& w_B) {
  // For Z-Y-X angles: R(2,1) = sin(roll) cos(pitch), R(2,2) = cos(roll) cos(pitch),
  // R(2,0) = -sin(pitch); cos(pitch) >= 0 on the principal branch.
  // Entries of a rotation matrix are bounded by 1: no overflow for hypot to guard against.
  const double cp = std::sqrt(R_WB(2, 1) * R_WB(2, 1) + R_WB(2, 2) * R_WB(2, 2));
  const double sr = R_WB(2, 1) / cp;
  const double cr = R_WB(2, 2) / cp;
  const double tp = -R_WB(2, 0) / cp;
  return {w_B.x() + sr * tp * w_B.y() + cr * tp * w_B.z(),  //
          cr * w_B.y() - sr * w_B.z(),                     //
          (sr * w_B.y() + cr * w_B.z()) / cp};
}

/// Tilt (rad): the angle between body z and world z.
double tilt_angle(const Mat3& R_WB);

/// The rotation of q / |q| for any non-zero q, without a square root: the unit-quaternion
/// formula with every product scaled by 1 / |q|^2. RK4 stages carry slightly non-unit q.
inline Mat3 rotation_of(const Quat& q) {
  const double s = 2.0 / q.squaredNorm();
  const double x = q.x(), y = q.y(), z = q.z(), w = q.w();
  Mat3 R;
  R << 1.0 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y),  //
      s * (x * y + w * z), 1.0 - s * (x * x + z * z), s * (y * z - w * x),   //
      s * (x * z - w * y), s * (y * z + w * x), 1.0 - s * (x * x + y * y);
  return R;
}

/// cos(tilt) = R_WB(2,2) = 1 - 2 (qx^2 + qy^2) of a unit quaternion, without the full matrix.
inline double cos_tilt(const Quat& q_WB) {
  return 1.0 - 2.0 * (q_WB.x() * q_WB.x() + q_WB.y() * q_WB.y());
}

}  // namespace quadforce
