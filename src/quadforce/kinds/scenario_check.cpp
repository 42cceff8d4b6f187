#include "quadforce/kinds/scenario_check.hpp"

#include <charconv>
#include <stdexcept>
#include <utility>

#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/sim/number_text.hpp"

namespace quadforce {
namespace {

/// The time plan's checks (tick_plan), each at the key it is about.
std::optional<ScenarioIssue> check_time(const TimeSettings& t) {
  if (!(t.physics_dt_s >= kMinPhysicsDt_s && t.physics_dt_s <= kMaxPhysicsDt_s)) {
    return ScenarioIssue{"physics_dt", "expected a number in [1e-06, 1] s"};
  }
  const struct {
    const char* key;
    double value;
  } periods[] = {{"duration", t.duration_s}, {"control_dt", t.control_dt_s}, {"output.dt", t.output_dt_s}};
  for (const auto& p : periods) {
    if (exceeds_step_limit(p.value, t.physics_dt_s)) {
      return ScenarioIssue{p.key, "expected at most " + std::to_string(kMaxPhysicsSteps) +
                                      " physics steps (" + p.key + " / physics_dt)"};
    }
    if (whole_ratio(p.value, t.physics_dt_s) == 0) {
      return ScenarioIssue{p.key, "expected a positive integer multiple of physics_dt = " +
                                      number_text(t.physics_dt_s) + " s"};
    }
  }
  return std::nullopt;
}

/// The sensor model's checks across keys (its keys' own ranges are the schema's).
std::optional<ScenarioIssue> check_sensors(const SensorParams& p, double physics_dt_s) {
  const SensorParams defaults;
  if (p.model != SensorModel::kSampledForce) {
    if (p.force_sample_period_s != defaults.force_sample_period_s) {
      return ScenarioIssue{"sensors.force_sample_period",
                           "used by sensors.model sampled_force only; leave it out"};
    }
    if (p.force_delay_s != defaults.force_delay_s) {
      return ScenarioIssue{"sensors.force_delay", "used by sensors.model sampled_force only; leave it out"};
    }
    return std::nullopt;
  }
  const long long every = whole_ratio(p.force_sample_period_s, physics_dt_s);
  if (every == 0) {
    return ScenarioIssue{"sensors.force_sample_period",
                         "expected a positive integer multiple of physics_dt = " +
                             number_text(physics_dt_s) + " s"};
  }
  const long long delay = p.force_delay_s == 0.0 ? 0 : whole_ratio(p.force_delay_s, physics_dt_s);
  if (p.force_delay_s != 0.0 && delay == 0) {
    return ScenarioIssue{"sensors.force_delay", "expected 0 or an integer multiple of physics_dt = " +
                                                    number_text(physics_dt_s) + " s"};
  }
  if (delay > SampledForceSensor::kMaxDelaySamples * every) {
    return ScenarioIssue{"sensors.force_delay",
                         "expected at most " + std::to_string(SampledForceSensor::kMaxDelaySamples) +
                             " force_sample_period (the samples in flight), got " +
                             number_text(p.force_delay_s) + " s"};
  }
  return std::nullopt;
}

/// A surface's checks across keys: each normal law's own keys, and no other's; friction's.
/// `key`: where it is ("environment.surface", "environment.planes[1]").
std::optional<ScenarioIssue> check_surface(const SurfaceParams& p, const std::string& key) {
  const SurfaceParams defaults;
  const auto at = [&](const char* name) { return key + "." + name; };
  if (p.normal_law == NormalLaw::kLinear) {
    if (p.hunt_crossley_exponent != defaults.hunt_crossley_exponent) {
      return ScenarioIssue{at("hunt_crossley_exponent"),
                           "used by " + at("normal_law") + " hunt_crossley only; leave it out"};
    }
    if (p.hunt_crossley_damping_s_per_m != defaults.hunt_crossley_damping_s_per_m) {
      return ScenarioIssue{at("hunt_crossley_damping"),
                           "used by " + at("normal_law") + " hunt_crossley only; leave it out"};
    }
  } else if (p.damping_N_s_per_m != defaults.damping_N_s_per_m) {
    return ScenarioIssue{at("damping"), "used by " + at("normal_law") +
                                            " linear only (hunt_crossley damps through "
                                            "hunt_crossley_damping); leave it out"};
  }
  const FrictionParams& f = p.friction;
  if (f.mu_kinetic > f.mu_static) {
    return ScenarioIssue{at("friction.kinetic"), "expected at most friction.static = " +
                                                     number_text(f.mu_static) + ", got " +
                                                     number_text(f.mu_kinetic)};
  }
  if (f.mu_static == 0.0 && (f.stiffness_N_per_m != defaults.friction.stiffness_N_per_m ||
                             f.damping_N_s_per_m != defaults.friction.damping_N_s_per_m)) {
    return ScenarioIssue{f.stiffness_N_per_m != defaults.friction.stiffness_N_per_m
                             ? at("friction.stiffness")
                             : at("friction.damping"),
                         "used with " + at("friction.static") + " > 0 only; leave it out"};
  }
  return std::nullopt;
}

/// The environment's checks: its surface's and each plane's.
std::optional<ScenarioIssue> check_environment(const PlantModel& p) {
  if (std::optional<ScenarioIssue> issue = check_surface(p.surface, "environment.surface")) {
    return issue;
  }
  if (p.surface.touches_tool) {
    return ScenarioIssue{"environment.surface.touches",
                         "the surface is always touched at the tool; the key is of "
                         "environment.planes' items: leave it out"};
  }
  if (p.planes.size() > kMaxPlanes) {
    return ScenarioIssue{"environment.planes", "expected at most " + std::to_string(kMaxPlanes) +
                                                   " planes, got " +
                                                   std::to_string(p.planes.size())};
  }
  for (std::size_t i = 0; i < p.planes.size(); ++i) {
    const std::string key = "environment.planes[" + std::to_string(i) + "]";
    if (std::optional<ScenarioIssue> issue = check_surface(p.planes[i], key)) return issue;
  }
  return std::nullopt;
}


/// The horizontal mode's checks: the position loop's keys only with it, the roll and pitch
/// schedules only without it (it sets them), the paper kind's structure (and its contact
/// moment's compensation) only with that kind.
std::optional<ScenarioIssue> check_horizontal(const Scenario& s) {
  const PositionLoopParams& p = s.gains.position;
  const PositionLoopParams defaults;
  const bool paper = s.controller_kind == "paper";
  if (s.gains.contact_moment != ContactMoment::kIgnored && !paper) {
    return ScenarioIssue{"controller.contact_moment",
                         "the compensation is the paper kind's; controller.kind '" +
                             s.controller_kind + "' meets the contact moment itself"};
  }
  if (p.mode == HorizontalMode::kPosition) {
    if (!paper) {
      return ScenarioIssue{"controller.horizontal",
                           "the position loop is the paper kind's; controller.kind '" +
                               s.controller_kind + "' reads references.x and .y itself"};
    }
    if (s.references.roll_rad.is_set()) {
      return ScenarioIssue{"references.roll", "set by the position loop with "
                                              "controller.horizontal position; leave it out"};
    }
    if (s.references.pitch_rad.is_set()) {
      return ScenarioIssue{"references.pitch", "set by the position loop with "
                                               "controller.horizontal position; leave it out"};
    }
    return std::nullopt;
  }
  const char* const only = "used by controller.horizontal position only; leave it out";
  if (p.gains.kp != defaults.gains.kp || p.gains.ki != defaults.gains.ki ||
      p.gains.kd != defaults.gains.kd || p.gains.integral_limit != defaults.gains.integral_limit) {
    return ScenarioIssue{"controller.position", only};
  }
  if (p.max_tilt_rad != defaults.max_tilt_rad) return ScenarioIssue{"controller.max_tilt", only};
  if (paper && s.references.x_m.is_set()) {
    return ScenarioIssue{"references.x", std::string(only) + " (controller.kind paper)"};
  }
  if (paper && s.references.y_m.is_set()) {
    return ScenarioIssue{"references.y", std::string(only) + " (controller.kind paper)"};
  }
  return std::nullopt;
}

/// A message's leading scenario key ("a.b_c.d: ..."), or empty.
std::string leading_key(const std::string& message) {
  const std::size_t colon = message.find(": ");
  if (colon == std::string::npos || colon == 0) return {};
  const std::string key = message.substr(0, colon);
  if (key.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_.") != std::string::npos ||
      key.front() == '.' || key.back() == '.' || key.find("..") != std::string::npos) {
    return {};
  }
  return key;
}

}  // namespace

std::optional<ScenarioIssue> check_scenario(const Scenario& s) {
  if (std::optional<ScenarioIssue> issue = check_time(s.time)) return issue;
  if (std::optional<ScenarioIssue> issue = check_sensors(s.sensors, s.time.physics_dt_s)) return issue;
  if (std::optional<ScenarioIssue> issue = check_environment(s.plant)) return issue;
  if (std::optional<ScenarioIssue> issue = check_horizontal(s)) return issue;
  ControllerRegistry& registry = controller_registry();
  if (!registry.contains(s.controller_kind)) {
    std::string names;
    for (const std::string& k : registry.kinds()) names += (names.empty() ? "" : ", ") + k;
    return ScenarioIssue{"controller.kind", "expected a registered controller kind (" + names +
                                                "), got '" + s.controller_kind + "'"};
  }
  if (std::optional<ControllerParamIssue> issue = controller_params_issue(
          s.controller_kind, registry.params(s.controller_kind), s.controller_params)) {
    return ScenarioIssue{std::move(issue->key), std::move(issue->message)};
  }
  if (registry.has_check(s.controller_kind)) return registry.check(s);
  try {
    (void)registry.make(s);
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    const std::string key = leading_key(message);
    if (!key.empty()) return ScenarioIssue{key, message.substr(key.size() + 2)};
    return ScenarioIssue{"controller.kind", "the controller '" + s.controller_kind +
                                                "' refuses this scenario: " + message};
  }
  return std::nullopt;
}

}  // namespace quadforce
