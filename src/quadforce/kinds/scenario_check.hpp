// The one verdict on a scenario: every check that running it makes (the time plan the
// Simulator derives, the controller registry's kind and the controller's own parameter checks,
// such as the hybrid force mode's), made without running it. The scenario reader
// (io/scenario_yaml.hpp) calls it on every scenario it loads and reports the issue at the
// key's file line or --set, so `validate`, Python's `load`, `sweep` (every point, before its
// first run), `tune` (before its first evaluation), `analyze` and `run` give one message.
#pragma once

#include <optional>
#include <string>

#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce {

/// The first issue of `scenario` in the order a run meets them (the time plan, then the
/// controller), or nullopt when `quadforce run` would start it. A kind with a check of its own
/// (ControllerKind::check) is checked by it; for any other this builds the controller once
/// through controller_registry() and reports
/// what its factory throws (std::invalid_argument): a message that starts with a scenario key
/// and ": " is reported at that key, any other at controller.kind.
std::optional<ScenarioIssue> check_scenario(const Scenario& scenario);

}  // namespace quadforce
