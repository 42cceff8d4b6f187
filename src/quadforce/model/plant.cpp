#include "quadforce/model/plant.hpp"

namespace quadforce {

namespace {

PlantCoefficients<double> coefficients_of(const PlantModel& m, const RotorMixer& mixer) {
  const Vec3& J = m.vehicle.inertia_kg_m2;
  const Vec3 inverse_J = J.cwiseInverse();
  PlantCoefficients<double> c{1.0 / m.vehicle.mass_kg,
          m.gravity_m_s2,
          J.x(),
          J.y(),
          J.z(),
          inverse_J.x(),
          inverse_J.y(),
          inverse_J.z(),
          coefficients_of(m.ceiling),
          m.vehicle.rotor.time_constant_s,
          m.vehicle.rotor.thrust_min_N,
          m.vehicle.rotor.thrust_max_N,
          {}};
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) c.rotor_allocation_columns[j][i] = mixer.allocation_matrix()(i, j);
  }
  return c;
}

void copy_to(const Vec4& v, double (&a)[4]) {
  for (int i = 0; i < 4; ++i) a[i] = v[i];
}

}  // namespace

Plant::Plant(const PlantModel& model)
    : model_(model),
      mixer_(model.vehicle.arm_length_m, model.vehicle.yaw_moment_coefficient_m),
      coefficients_(coefficients_of(model, mixer_)),
      has_lag_(model.vehicle.rotor.time_constant_s > 0.0),
      tool_at_cg_(model.vehicle.tool_offset_B_m.isZero(0.0)) {}

Vec4 Plant::saturate(const Vec4& thrust_command_N) const {
  Vec4 F;
  for (int i = 0; i < 4; ++i) F[i] = saturated_thrust(coefficients_, thrust_command_N[i]);
  return F;
}

// Out of line: the hot path, a tool at the centre of gravity, stays small.
[[gnu::noinline]] ContactState Plant::contact_at_tool(const Vec3& p_W, const Vec3& v_W,
                                                      const Quat& q, const Vec3& w_B) const {
  return ceiling_contact(model_.ceiling, model_.vehicle.tool_offset_B_m, p_W, v_W,
                         rotation_of(q), w_B);
}

template <std::size_t n>
[[gnu::always_inline]] inline ContactWrench<double> Plant::contact_wrench(
    const std::array<double, n>& s, const double (&z_W_in_B)[3]) const {
  if (tool_at_cg_) {
    return ceiling_wrench_at_cg(coefficients_.ceiling, s[2], s[5], z_W_in_B, s[10], s[11], s[12]);
  }
  const ContactState c = contact_at_tool(Vec3(s[0], s[1], s[2]), Vec3(s[3], s[4], s[5]),
                                         Quat(s[9], s[6], s[7], s[8]), Vec3(s[10], s[11], s[12]));
  return {c.normal_force_N, c.torque_B_Nm.x(), c.torque_B_Nm.y(), c.torque_B_Nm.z()};
}

// plant_rates' contact argument for this plant.
auto Plant::contact_law() const {
  return [this](const auto& s, const double(&z_W_in_B)[3]) { return contact_wrench(s, z_W_in_B); };
}

VehicleStateDerivative Plant::derivative(const VehicleState& x,
                                         const Vec4& saturated_command_N) const {
  const auto contact = contact_law();
  double F[4], U[4];
  copy_to(saturated_command_N, F);
  VehicleStateDerivative d;
  const auto unpack = [&d](const auto& k) {
    d.p_dot = Vec3(k[0], k[1], k[2]);
    d.v_dot = Vec3(k[3], k[4], k[5]);
    d.q_dot = Vec4(k[6], k[7], k[8], k[9]);
    d.w_dot = Vec3(k[10], k[11], k[12]);
  };
  if (has_lag_) {
    double thrust[4];
    copy_to(x.rotor_thrust_N, thrust);
    rotor_wrench(coefficients_, thrust, U);
    const FlatState<double, true> k =
        plant_rates<double, true>(coefficients_, flatten<true>(x), U, F, contact);
    unpack(k);
    d.thrust_dot = Vec4(k[13], k[14], k[15], k[16]);
  } else {
    rotor_wrench(coefficients_, F, U);
    unpack(plant_rates<double, false>(coefficients_, flatten<false>(x), U, F, contact));
  }
  return d;
}

template <bool kLag>
VehicleState Plant::rk4_step_of(const VehicleState& x0, const Vec4& saturated_command_N,
                                double dt_s) const {
  double F[4];
  copy_to(saturated_command_N, F);
  double held_U[4] = {};
  if constexpr (!kLag) rotor_wrench(coefficients_, F, held_U);
  return unflatten<kLag>(
      rk4_rates_step<double, kLag>(coefficients_, flatten<kLag>(x0), F, held_U, dt_s,
                                   contact_law()),
      saturated_command_N);
}

VehicleState Plant::rk4_step(const VehicleState& x, const Vec4& saturated_command_N,
                             double dt_s) const {
  return has_lag_ ? rk4_step_of<true>(x, saturated_command_N, dt_s)
                  : rk4_step_of<false>(x, saturated_command_N, dt_s);
}

}  // namespace quadforce
