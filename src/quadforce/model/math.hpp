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

#include "quadforce/model/number.hpp"

namespace quadforce {

// Fixed-size types whose size is a multiple of 16 bytes (4-vectors, 4x4 matrices, quaternions)
// are unaligned (Eigen::DontAlign): Eigen aligns them to 16 bytes in an SSE build and to 32 in an
// AVX build, so a struct holding one would have another layout in a program built with -mavx
// than in the library, and every number after it would be read from the wrong place. Unaligned,
// their layout is the same in every build (Eigen's "Structures having Eigen members" page).
// 3-vectors and 3x3 matrices are never aligned beyond a double.
using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Matrix<double, 4, 1, Eigen::DontAlign>;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix<double, 4, 4, Eigen::DontAlign>;
using Quat = Eigen::Quaternion<double, Eigen::DontAlign>;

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

/// wrap_angle in each lane; lanes out of range take the scalar path. (A template, so that only
/// the code built for lanes instantiates it.)
template <class T>
  requires kIsLanes<T>
[[gnu::always_inline]] inline T wrap_angle(const T& angle_rad) {
  if (all((angle_rad >= broadcast<T>(-kPi)) & (angle_rad < broadcast<T>(kPi)))) {
    return angle_rad;
  }
  return per_lane(angle_rad, [](double a) { return wrap_angle(a); });
}

/// The entries of R_WB that a tick reads, from the unit quaternion q_WB (coefficients x, y, z,
/// w): the first column's first two entries (for yaw) and the last row (z_W in body axes).
/// The products of Eigen's toRotationMatrix, in its order, so that both give the same bits.
template <class T>
struct RotationEntries {
  T r00, r10, r20, r21, r22;
};

template <class T>
[[gnu::always_inline]] inline RotationEntries<T> rotation_entries(const T& x, const T& y,
                                                                  const T& z, const T& w) {
  const T tx = 2.0 * x;
  const T ty = 2.0 * y;
  const T tz = 2.0 * z;
  const T txx = tx * x, txy = ty * x, txz = tz * x;
  const T tyy = ty * y, tyz = tz * y, tzz = tz * z;
  const T twx = tx * w, twy = ty * w, twz = tz * w;
  return {1.0 - (tyy + tzz), txy + twz, txz - twy, tyz + twx, 1.0 - (txx + tyy)};
}

/// Z-Y-X Euler angles (rad) of a rotation from its entries; yaw in [-pi, pi]. atan2 and asin
/// run lane by lane (the library's results, for one lane or several).
template <class T>
struct EulerAngles {
  T roll_rad, pitch_rad, yaw_rad;
};

template <class T>
[[gnu::always_inline]] inline EulerAngles<T> euler_from_entries(const RotationEntries<T>& R) {
  EulerAngles<T> e{R.r21, R.r20, R.r10};  // every lane is then overwritten
  if constexpr (kIsLanes<T>) {
    for (int i = 0; i < kLaneCount; ++i) {
      e.roll_rad[i] = std::atan2(R.r21[i], R.r22[i]);
      e.pitch_rad[i] = std::asin(std::clamp(-R.r20[i], -1.0, 1.0));
      e.yaw_rad[i] = std::atan2(R.r10[i], R.r00[i]);
    }
  } else {
    e.roll_rad = std::atan2(R.r21, R.r22);
    e.pitch_rad = std::asin(std::clamp(-R.r20, -1.0, 1.0));
    e.yaw_rad = std::atan2(R.r10, R.r00);
  }
  return e;
}

/// Z-Y-X Euler angles of a rotation; yaw in [-pi, pi].
inline EulerZYX euler_from_rotation(const Mat3& R_WB) {
  const EulerAngles<double> e = euler_from_entries<double>(
      {R_WB(0, 0), R_WB(1, 0), R_WB(2, 0), R_WB(2, 1), R_WB(2, 2)});
  return {e.roll_rad, e.pitch_rad, e.yaw_rad};
}

/// Unit quaternion q_WB of the Z-Y-X Euler angles.
Quat quaternion_from_euler(const EulerZYX& euler);

/// Z-Y-X Euler-angle rates (rad/s) from body rates w_B (rad/s), given the last row of R_WB,
/// read from the matrix without trigonometry. Singular at pitch = +-pi/2; the simulation
/// envelope stops a run long before that.
template <class T>
struct EulerRates {
  T roll_rad_s, pitch_rad_s, yaw_rad_s;
};

template <class T>
[[gnu::always_inline]] inline EulerRates<T> euler_rates_from_row(const T& r20, const T& r21,
                                                                  const T& r22, const T& wx,
                                                                  const T& wy, const T& wz) {
  // For Z-Y-X angles: R(2,1) = sin(roll) cos(pitch), R(2,2) = cos(roll) cos(pitch),
  // R(2,0) = -sin(pitch); cos(pitch) >= 0 on the principal branch.
  // Entries of a rotation matrix are bounded by 1: no overflow for hypot to guard against.
  // With c2 = cos^2(pitch) = r21^2 + r22^2: yaw rate = (r21 wy + r22 wz) / c2, roll rate =
  // wx - r20 * yaw rate, pitch rate = (r22 wy - r21 wz) / cos(pitch). Only the pitch rate
  // waits for the square root, and no result waits for two divisions in a row.
  const T c2 = r21 * r21 + r22 * r22;
  const T cp = per_lane(c2, [](double v) { return std::sqrt(v); });
  const T yaw_rate = (r21 * wy + r22 * wz) / c2;
  return {wx - r20 * yaw_rate, (r22 * wy - r21 * wz) / cp, yaw_rate};
}

/// euler_rates_from_row on a whole matrix and vector.
inline Vec3 euler_rates_from_body_rates(const Mat3& R_WB, const Vec3& w_B) {
  const EulerRates<double> r = euler_rates_from_row<double>(R_WB(2, 0), R_WB(2, 1), R_WB(2, 2),
                                                            w_B.x(), w_B.y(), w_B.z());
  return {r.roll_rad_s, r.pitch_rad_s, r.yaw_rad_s};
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

}  // namespace quadforce
