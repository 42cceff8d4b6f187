#include "quadforce/control/force_controller.hpp"

#include <stdexcept>

namespace quadforce {

ForceController::ForceController(const ForceControlParams& params, double dt_s)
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
}

}  // namespace quadforce
