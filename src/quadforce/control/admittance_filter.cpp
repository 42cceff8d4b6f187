#include "quadforce/control/admittance_filter.hpp"

#include <stdexcept>

#include <unsupported/Eigen/MatrixFunctions>

namespace quadforce {

AdmittanceFilter::AdmittanceFilter(const AdmittanceParams& params, double dt_s) : dt_s_(dt_s) {
  if (!(dt_s > 0.0)) throw std::invalid_argument("AdmittanceFilter: dt must be > 0");
  if (!(params.a > 0.0)) throw std::invalid_argument("AdmittanceFilter: a must be > 0");
  // [A B; 0 0]: its exponential holds Phi and Gamma; its first-order truncation is Euler.
  Eigen::Matrix3d augmented = Eigen::Matrix3d::Zero();
  augmented(0, 1) = 1.0;
  augmented(1, 0) = -params.k / params.a;
  augmented(1, 1) = -params.b / params.a;
  augmented(1, 2) = 1.0 / params.a;
  const Eigen::Matrix3d discrete =
      params.discretisation == FilterDiscretisation::kExactZoh
          ? Eigen::Matrix3d((augmented * dt_s).exp())
          : Eigen::Matrix3d(Eigen::Matrix3d::Identity() + augmented * dt_s);
  coefficients_ = {discrete(0, 0), discrete(0, 1), discrete(1, 0), discrete(1, 1),
                   discrete(0, 2), discrete(1, 2)};
}

}  // namespace quadforce
