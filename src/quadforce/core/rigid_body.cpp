#include "quadforce/core/rigid_body.hpp"

namespace quadforce {

Plant::Plant(const PlantModel& model)
    : model_(model),
      mixer_(model.vehicle.arm_length_m, model.vehicle.yaw_moment_coefficient_m),
      inverse_inertia_(model.vehicle.inertia_kg_m2.cwiseInverse()),
      inverse_mass_(1.0 / model.vehicle.mass_kg),
      has_lag_(model.vehicle.rotor.time_constant_s > 0.0),
      tool_at_cg_(model.vehicle.tool_offset_B_m.isZero(0.0)) {}

Vec4 Plant::saturate(const Vec4& thrust_command_N) const {
  const RotorParams& r = model_.vehicle.rotor;
  return thrust_command_N.cwiseMax(r.thrust_min_N).cwiseMin(r.thrust_max_N);
}

template <bool kLag>
Plant::FlatState<kLag> Plant::flatten(const VehicleState& x) {
  FlatState<kLag> s;
  s.template segment<3>(0) = x.p_W_m;
  s.template segment<3>(3) = x.v_W_m_s;
  s.template segment<4>(6) = x.q_WB.coeffs();
  s.template segment<3>(10) = x.w_B_rad_s;
  if constexpr (kLag) s.template segment<4>(13) = x.rotor_thrust_N;
  return s;
}

// Out of line: the hot path, a tool at the centre of gravity, stays small.
[[gnu::noinline]] ContactState Plant::contact_at_tool(const Vec3& p_W, const Vec3& v_W,
                                                      const Quat& q, const Vec3& w_B) const {
  return ceiling_contact(model_.ceiling, model_.vehicle.tool_offset_B_m, p_W, v_W,
                         rotation_of(q), w_B);
}

// Written in scalars on the flat state, forming only the parts of R_WB that the dynamics
// read: it runs four times per physics step and is the simulator's hottest code.
template <bool kLag>
[[gnu::always_inline]] inline Plant::FlatState<kLag> Plant::flat_derivative(
    const FlatState<kLag>& s, const Vec4& saturated_command_N, const Vec4& U_without_lag) const {
  const VehicleParams& v = model_.vehicle;
  const double qx = s[6], qy = s[7], qz = s[8], qw = s[9];
  const double wx = s[10], wy = s[11], wz = s[12];

  Vec4 U;
  if constexpr (kLag) {
    U = mixer_.wrench(s.template segment<4>(13));
  } else {
    U = U_without_lag;
  }

  // The third column (z_B in W) and third row (z_W in B) of the rotation of q / |q|, the
  // same products as rotation_of: RK4 stages carry slightly non-unit q.
  const double two_over_n2 = 2.0 / (qx * qx + qy * qy + qz * qz + qw * qw);
  const double r22 = 1.0 - two_over_n2 * (qx * qx + qy * qy);
  const double r02 = two_over_n2 * (qx * qz + qw * qy);
  const double r12 = two_over_n2 * (qy * qz - qw * qx);
  ContactState c;
  if (tool_at_cg_) {
    if (s[2] > model_.ceiling.height_m) {  // else no contact: skip the row and the call
      c = ceiling_contact_at_cg(
          model_.ceiling, s[2], s[5],
          Vec3(two_over_n2 * (qx * qz - qw * qy), two_over_n2 * (qy * qz + qw * qx), r22),
          Vec3(wx, wy, wz));
    }
  } else {
    c = contact_at_tool(s.template segment<3>(0), s.template segment<3>(3), Quat(qw, qx, qy, qz),
                        s.template segment<3>(10));
  }

  FlatState<kLag> d;
  d[0] = s[3];
  d[1] = s[4];
  d[2] = s[5];
  // The ceiling's force is vertical: (0, 0, -f_n).
  d[3] = r02 * U[0] * inverse_mass_;
  d[4] = r12 * U[0] * inverse_mass_;
  d[5] = (r22 * U[0] - c.normal_force_N) * inverse_mass_ - model_.gravity_m_s2;

  // q_dot = 1/2 q (x) (0, w), Hamilton product, on the (x, y, z, w) coefficient order.
  d[6] = 0.5 * (qw * wx + qy * wz - qz * wy);
  d[7] = 0.5 * (qw * wy + qz * wx - qx * wz);
  d[8] = 0.5 * (qw * wz + qx * wy - qy * wx);
  d[9] = -0.5 * (qx * wx + qy * wy + qz * wz);

  // J w_dot = tau - w x (J w), J diagonal.
  const Vec3& J = v.inertia_kg_m2;
  const double hx = J.x() * wx, hy = J.y() * wy, hz = J.z() * wz;
  d[10] = inverse_inertia_.x() * (U[1] + c.torque_B_Nm.x() - (wy * hz - wz * hy));
  d[11] = inverse_inertia_.y() * (U[2] + c.torque_B_Nm.y() - (wz * hx - wx * hz));
  d[12] = inverse_inertia_.z() * (U[3] + c.torque_B_Nm.z() - (wx * hy - wy * hx));

  if constexpr (kLag) {
    d.template segment<4>(13) =
        (saturated_command_N - s.template segment<4>(13)) / v.rotor.time_constant_s;
  }
  return d;
}

VehicleStateDerivative Plant::derivative(const VehicleState& x,
                                         const Vec4& saturated_command_N) const {
  VehicleStateDerivative d;
  const auto unpack = [&d](const auto& flat) {
    d.p_dot = flat.template segment<3>(0);
    d.v_dot = flat.template segment<3>(3);
    d.q_dot = flat.template segment<4>(6);
    d.w_dot = flat.template segment<3>(10);
  };
  if (has_lag_) {
    const FlatState<true> flat =
        flat_derivative<true>(flatten<true>(x), saturated_command_N, Vec4::Zero());
    unpack(flat);
    d.thrust_dot = flat.segment<4>(13);
  } else {
    unpack(flat_derivative<false>(flatten<false>(x), saturated_command_N,
                                  mixer_.wrench(saturated_command_N)));
  }
  return d;
}

template <bool kLag>
VehicleState Plant::rk4_step_of(const VehicleState& x0, const Vec4& saturated_command_N,
                                double dt_s) const {
  const Vec4 U = kLag ? Vec4::Zero() : mixer_.wrench(saturated_command_N);
  const Vec4& F = saturated_command_N;
  const FlatState<kLag> x = flatten<kLag>(x0);
  const FlatState<kLag> k1 = flat_derivative<kLag>(x, F, U);
  const FlatState<kLag> k2 = flat_derivative<kLag>(x + (0.5 * dt_s) * k1, F, U);
  const FlatState<kLag> k3 = flat_derivative<kLag>(x + (0.5 * dt_s) * k2, F, U);
  const FlatState<kLag> k4 = flat_derivative<kLag>(x + dt_s * k3, F, U);
  const FlatState<kLag> next = x + (dt_s / 6.0) * (k1 + 2.0 * (k2 + k3) + k4);

  VehicleState y;
  y.p_W_m = next.template segment<3>(0);
  y.v_W_m_s = next.template segment<3>(3);
  y.q_WB.coeffs() = next.template segment<4>(6);
  y.q_WB.normalize();
  y.w_B_rad_s = next.template segment<3>(10);
  if constexpr (kLag) {
    y.rotor_thrust_N = next.template segment<4>(13);
  } else {
    y.rotor_thrust_N = saturated_command_N;
  }
  return y;
}

VehicleState Plant::rk4_step(const VehicleState& x, const Vec4& saturated_command_N,
                             double dt_s) const {
  return has_lag_ ? rk4_step_of<true>(x, saturated_command_N, dt_s)
                  : rk4_step_of<false>(x, saturated_command_N, dt_s);
}

}  // namespace quadforce
