// Scenario texts shared by the suites that load them.
#pragma once

#include <string>

namespace quadforce::testing_support {

/// The smallest valid scenario (5 lines); tests append keys from line 6 on.
inline const std::string kMinimalScenario =
    "duration: 1.0\n"
    "physics_dt: 0.001\n"
    "control_dt: 0.001\n"
    "references:\n"
    "  z: 1.0\n";

/// A valid scenario with no vehicle, envelope or force_control section, so that overrides must
/// create them; 7 lines, so that a key appended to it is on line 8 on.
inline const std::string kOverrideBase =
    "duration: 1.0\n"
    "physics_dt: 0.001\n"
    "control_dt: 0.001\n"
    "references:\n"
    "  z: 1.0\n"
    "initial:\n"
    "  position: [0.0, 0.0, 0.5]\n";

}  // namespace quadforce::testing_support
