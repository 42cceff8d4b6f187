// The paper's controller as a scenario describes it.
#pragma once

#include "quadforce/control/paper_controller.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce {

/// The gains, the force loop and the control period of `scenario`, and the vehicle as the
/// controller assumes it: the plant's m, g, l and C (the paper's assumption of exact knowledge).
PaperControllerParams paper_controller_params(const Scenario& scenario);

}  // namespace quadforce
