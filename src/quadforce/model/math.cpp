#include "quadforce/model/math.hpp"

#include <algorithm>
#include <cmath>

namespace quadforce {

double wrap_angle_out_of_range(double angle_rad) {
  const double two_pi = 2.0 * kPi;
  double wrapped = std::fmod(angle_rad + kPi, two_pi);
  if (wrapped < 0.0) wrapped += two_pi;
  return wrapped - kPi;
}

Quat quaternion_from_euler(const EulerZYX& euler) {
  return Quat(Eigen::AngleAxisd(euler.yaw_rad, Vec3::UnitZ()) *
              Eigen::AngleAxisd(euler.pitch_rad, Vec3::UnitY()) *
              Eigen::AngleAxisd(euler.roll_rad, Vec3::UnitX()));
}

double tilt_angle(const Mat3& R_WB) { return std::acos(std::clamp(R_WB(2, 2), -1.0, 1.0)); }

}  // namespace quadforce
