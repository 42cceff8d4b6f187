#include "quadforce/control/force_controller.hpp"

#include <cmath>
#include <stdexcept>

namespace quadforce {

ForceController::ForceController(const ForceControlParams& params, double dt_s,
                                 const PidGains& altitude, double mass_kg,
                                 DerivativeSource derivative)
    : structure_{params.mode, params.correction_sign, params.engage} {
  const double k = params.filter.k;
  const double k_e = params.assumed_stiffness_N_per_m;
  if (params.mode == ForceControlMode::kImpedanceReference && !(k > 0.0 && k_e > 0.0)) {
    throw std::invalid_argument(
        "ForceController: impedance_reference needs filter k > 0 and an assumed stiffness > 0");
  }
  coefficients_.filter = AdmittanceFilter(params.filter, dt_s).coefficients();
  coefficients_.engage_threshold_N = params.engage_threshold_N;
  coefficients_.engage_time_s = params.engage_time_s;
  coefficients_.correction_min_m = params.correction_min_m;
  coefficients_.correction_max_m = params.correction_max_m;
  coefficients_.assumed_ceiling_height_m = params.assumed_ceiling_height_m;
  coefficients_.k_eff_N_per_m = (k > 0.0 && k_e > 0.0) ? k * k_e / (k + k_e) : 0.0;

  const HybridForceParams& h = params.hybrid;
  coefficients_.band_low_m = params.assumed_ceiling_height_m - h.search_range_m;
  coefficients_.inverse_braking_distance_per_m =
      h.braking_distance_m > 0.0 ? 1.0 / h.braking_distance_m
                                 : std::numeric_limits<double>::infinity();
  coefficients_.approach_step_m = h.approach_speed_m_s * dt_s;
  coefficients_.contact_step_m = h.contact_speed_m_s * dt_s;
  coefficients_.ramp_step = h.force_ramp_s > 0.0 ? dt_s / h.force_ramp_s : 1.0;
  coefficients_.forgetting = std::exp(-dt_s / h.estimation_window_s);
  coefficients_.residual_gain_dt =
      dt_s / (h.residual_time_constant_s - hybrid_derivative_lead_s(altitude, derivative));
  coefficients_.prior_stiffness_N_per_m = k_e;
  coefficients_.mass_kg = mass_kg;
  coefficients_.position_stiffness_N_per_m = mass_kg * altitude.kp;
  coefficients_.position_damping_N_s_per_m = mass_kg * altitude.kd;
  coefficients_.two_zeta = 2.0 * h.damping_ratio;
  coefficients_.estimate_stiffness = h.estimate_stiffness ? 1.0 : 0.0;
}

}  // namespace quadforce
