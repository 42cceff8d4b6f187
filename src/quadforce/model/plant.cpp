#include "quadforce/model/plant.hpp"

#include <stdexcept>
#include <string>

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
          coefficients_of(m.surface),
          {},  // the planes, below
          m.vehicle.rotor.time_constant_s,
          m.vehicle.rotor.thrust_min_N,
          m.vehicle.rotor.thrust_max_N,
          {}};
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) c.rotor_allocation_columns[j][i] = mixer.allocation_matrix()(i, j);
  }
  // Absent planes: all zeros, stiffness 0 (no contact).
  for (std::size_t i = 0; i < kMaxPlanes; ++i) {
    c.planes[i] = i < m.planes.size() ? coefficients_of(m.planes[i]) : SurfaceCoefficients<double>{};
  }
  return c;
}

/// Bit i set where plane i touches the vehicle at its tool. Throws std::invalid_argument beyond
/// kMaxPlanes planes.
unsigned tool_planes_of(const PlantModel& m) {
  if (m.planes.size() > kMaxPlanes) {
    throw std::invalid_argument("environment.planes: expected at most " +
                                std::to_string(kMaxPlanes) + " planes, got " +
                                std::to_string(m.planes.size()));
  }
  unsigned bits = 0;
  for (std::size_t i = 0; i < m.planes.size(); ++i) {
    if (m.planes[i].touches_tool) bits |= 1u << i;
  }
  return bits;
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
      tool_(tool_offset_of(model.vehicle.tool_offset_B_m)),
      tool_planes_(tool_planes_of(model)),
      ceiling_(is_plain_ceiling(coefficients_)) {}

Vec4 Plant::saturate(const Vec4& thrust_command_N) const {
  Vec4 F;
  for (int i = 0; i < 4; ++i) F[i] = saturated_thrust(coefficients_, thrust_command_N[i]);
  return F;
}

// Out of line: the hot path, a tool at the centre of gravity, stays small.
template <bool kCeiling, std::size_t n>
[[gnu::noinline]] ContactWrench<double> Plant::contact_at_tool(
    const std::array<double, n>& s, const double (&z_W_in_B)[3],
    const FrictionAnchors<double>* anchors) const {
  return environment_wrench<kCeiling>(coefficients_, tool_, tool_planes_, s, z_W_in_B, anchors);
}

template <bool kCeiling, std::size_t n>
[[gnu::always_inline]] inline ContactWrench<double> Plant::contact_wrench(
    const std::array<double, n>& s, const double (&z_W_in_B)[3],
    const FrictionAnchors<double>* anchors) const {
  if (tool_.at_cg) {
    return environment_wrench<kCeiling>(coefficients_, ToolOffset{}, 0u, s, z_W_in_B, anchors);
  }
  return contact_at_tool<kCeiling>(s, z_W_in_B, anchors);
}

// plant_rates' contact argument for this plant, inlined into every RK4 stage. The ceiling
// branch has no friction and no planes (is_plain_ceiling).
template <bool kCeiling>
auto Plant::contact_law(const FrictionAnchors<double>* anchors) const {
  return [this, anchors](const auto& s, const double(&z_W_in_B)[3]) __attribute__((always_inline)) {
    return this->template contact_wrench<kCeiling>(s, z_W_in_B, kCeiling ? nullptr : anchors);
  };
}

ContactState Plant::contact(const VehicleState& x, const Vec3& z_W_in_B,
                            const FrictionAnchors<double>* anchors) const {
  const FlatState<double, false> s = flatten<false>(x);
  const double z[3] = {z_W_in_B.x(), z_W_in_B.y(), z_W_in_B.z()};
  return contact_state_of(
      ceiling_ ? environment_wrench<true>(coefficients_, tool_, tool_planes_, s, z,
                                          static_cast<const FrictionAnchors<double>*>(nullptr))
               : environment_wrench<false>(coefficients_, tool_, tool_planes_, s, z, anchors));
}

VehicleStateDerivative Plant::derivative(const VehicleState& x,
                                         const Vec4& saturated_command_N) const {
  // The ceiling branch of the law or the general one (the law is inlined either way).
  if (ceiling_) return derivative_of(x, saturated_command_N, contact_law<true>());
  return derivative_of(x, saturated_command_N, contact_law<false>());
}

template <class Contact>
VehicleStateDerivative Plant::derivative_of(const VehicleState& x, const Vec4& saturated_command_N,
                                            Contact contact) const {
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
                                double dt_s, const FrictionAnchors<double>* anchors) const {
  double F[4];
  copy_to(saturated_command_N, F);
  double held_U[4] = {};
  if constexpr (!kLag) rotor_wrench(coefficients_, F, held_U);
  return unflatten<kLag>(
      ceiling_
          ? rk4_rates_step<double, kLag>(coefficients_, flatten<kLag>(x0), F, held_U, dt_s,
                                         contact_law<true>())
          : rk4_rates_step<double, kLag>(coefficients_, flatten<kLag>(x0), F, held_U, dt_s,
                                         contact_law<false>(anchors)),
      saturated_command_N);
}

VehicleState Plant::rk4_step(const VehicleState& x, const Vec4& saturated_command_N,
                             double dt_s, const FrictionAnchors<double>* anchors) const {
  return has_lag_ ? rk4_step_of<true>(x, saturated_command_N, dt_s, anchors)
                  : rk4_step_of<false>(x, saturated_command_N, dt_s, anchors);
}

}  // namespace quadforce
