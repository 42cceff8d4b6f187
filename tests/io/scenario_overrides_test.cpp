// `key.path=value` overrides (quadforce run --set): applied to the parsed tree before
// validation, values parsed as YAML, errors attributed to the "--set <text>" that caused them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "support/scenario_texts.hpp"
#include "support/text_assertions.hpp"

namespace {

using quadforce::Scenario;
using quadforce::io::load_scenario;
using quadforce::io::ScenarioError;
using quadforce::io::ScenarioSource;

constexpr const char* kOrigin = "base.yaml";

// No vehicle, envelope or force_control section: overrides must create them.
const std::string& kBase = quadforce::testing_support::kOverrideBase;

Scenario load_with(const std::vector<std::string>& overrides) {
  return load_scenario(ScenarioSource{kOrigin, kBase, "base"}, overrides);
}

/// The ScenarioError message for these overrides, or nullopt if the scenario loads.
std::optional<std::string> rejection(const std::vector<std::string>& overrides,
                                     const std::string& text = kBase) {
  return quadforce::testing_support::error_message<ScenarioError>(
      [&] { load_scenario(ScenarioSource{kOrigin, text, "base"}, overrides); });
}

using quadforce::testing_support::contains;
using quadforce::testing_support::starts_with;

TEST(ScenarioOverrides, NumberReplacesTheFileValue) {
  const Scenario plain = load_with({});
  EXPECT_EQ(plain.time.duration_s, 1.0);
  const Scenario s = load_with({"duration=2.5", "vehicle.mass=1.5", "environment.surface.distance=7"});
  EXPECT_EQ(s.time.duration_s, 2.5);
  EXPECT_EQ(s.plant.vehicle.mass_kg, 1.5);
  EXPECT_EQ(s.plant.surface.point_W_m, quadforce::Vec3(0.0, 0.0, 7.0));
  EXPECT_EQ(s.plant.surface.distance_m(), 7.0);
  // Untouched values stay.
  EXPECT_EQ(s.time.physics_dt_s, plain.time.physics_dt_s);
  EXPECT_EQ(s.initial.position_W_m, plain.initial.position_W_m);
  EXPECT_EQ(s.plant.vehicle.arm_length_m, plain.plant.vehicle.arm_length_m);
}

TEST(ScenarioOverrides, LaterOverridesWin) {
  EXPECT_EQ(load_with({"vehicle.mass=2", "vehicle.mass=3"}).plant.vehicle.mass_kg, 3.0);
}

TEST(ScenarioOverrides, ListValue) {
  const Scenario s = load_with({"vehicle.inertia=[0.01,0.01,0.02]"});
  EXPECT_EQ(s.plant.vehicle.inertia_kg_m2, quadforce::Vec3(0.01, 0.01, 0.02));
  const Scenario p = load_with({"initial.position=[1, -2, 3.5]"});
  EXPECT_EQ(p.initial.position_W_m, quadforce::Vec3(1.0, -2.0, 3.5));
}

TEST(ScenarioOverrides, MappingValueReplacesASchedule) {
  const Scenario s =
      load_with({"references.z={initial: 1, changes: [{time: 0.5, value: 2, ramp: 0.25}]}"});
  ASSERT_EQ(s.references.z_m.changes().size(), 1u);
  EXPECT_EQ(s.references.z_m.initial_value(), 1.0);
  EXPECT_EQ(s.references.z_m.changes()[0].time_s, 0.5);
  EXPECT_EQ(s.references.z_m.changes()[0].value, 2.0);
  EXPECT_EQ(s.references.z_m.changes()[0].ramp_duration_s, 0.25);
  EXPECT_EQ(s.references.z_m(0.625), 1.5);
}

TEST(ScenarioOverrides, NullValueRemovesALimit) {
  const std::string with_limit = kBase + "vehicle:\n  rotor:\n    thrust_max: 4.0\n";
  EXPECT_EQ(load_scenario(ScenarioSource{kOrigin, with_limit, "b"}).plant.vehicle.rotor.thrust_max_N,
            4.0);
  const Scenario s = load_scenario(ScenarioSource{kOrigin, with_limit, "b"},
                                   {"vehicle.rotor.thrust_max=~"});
  EXPECT_EQ(s.plant.vehicle.rotor.thrust_max_N, std::numeric_limits<double>::infinity());
}

TEST(ScenarioOverrides, EmptyValueIsNull) {
  const std::string with_limit = kBase + "vehicle:\n  rotor:\n    thrust_min: 0.5\n";
  const Scenario s = load_scenario(ScenarioSource{kOrigin, with_limit, "b"},
                                   {"vehicle.rotor.thrust_min="});
  EXPECT_EQ(s.plant.vehicle.rotor.thrust_min_N, -std::numeric_limits<double>::infinity());
  // null is a type error for an ordinary number.
  const std::optional<std::string> m = rejection({"gravity="});
  ASSERT_TRUE(m.has_value());
  EXPECT_TRUE(starts_with(*m, "--set gravity=: gravity: expected a number >= 0 (m/s^2), got null"));
}

TEST(ScenarioOverrides, NestedKeyInAnAbsentSection) {
  const Scenario s = load_with({"envelope.max_tilt=0.5"});
  EXPECT_EQ(s.envelope.max_tilt_rad, 0.5);
  const Scenario f = load_with({"force_control.correction_limits.max=0.02",
                                "force_control.mode=force"});
  EXPECT_EQ(f.force_control.correction_max_m, 0.02);
  EXPECT_EQ(f.force_control.mode, quadforce::ForceControlMode::kForce);
  // The rest of the new section takes its defaults.
  EXPECT_EQ(f.force_control.correction_min_m, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(f.force_control.filter.b, 400.0);
}

TEST(ScenarioOverrides, WorksOnABuiltin) {
  const std::optional<ScenarioSource> src = quadforce::io::builtin_source("paper-force");
  ASSERT_TRUE(src.has_value());
  const Scenario s = load_scenario(*src, {"duration=11", "references.force=4"});
  EXPECT_EQ(s.time.duration_s, 11.0);
  EXPECT_EQ(s.references.force_N.initial_value(), 4.0);
  EXPECT_EQ(s.name, "paper-force");
}

TEST(ScenarioOverrides, UnknownKeyNamesTheOverride) {
  const std::optional<std::string> m = rejection({"vehicle.mas=2"});
  ASSERT_TRUE(m.has_value());
  EXPECT_TRUE(starts_with(*m, "--set vehicle.mas=2: vehicle.mas: unknown key 'mas'"));
  EXPECT_TRUE(contains(*m, "the keys here are: arm_length, inertia, mass"));

  const std::optional<std::string> top = rejection({"durration=2"});
  ASSERT_TRUE(top.has_value());
  EXPECT_TRUE(starts_with(*top, "--set durration=2: durration: unknown key 'durration'"));

  // A whole invented section is reported against the override that invented it.
  const std::optional<std::string> section = rejection({"foo.bar=1"});
  ASSERT_TRUE(section.has_value());
  EXPECT_TRUE(starts_with(*section, "--set foo.bar=1: foo: unknown key 'foo'; the keys here are: "))
      << *section;
}

TEST(ScenarioOverrides, MalformedOverride) {
  for (const std::string text : {"duration", "=1", ""}) {
    const std::optional<std::string> m = rejection({text});
    ASSERT_TRUE(m.has_value()) << text;
    EXPECT_TRUE(starts_with(*m, "--set " + text + ": expected key.path=value"));
  }
  for (const std::string text : {"vehicle..mass=1", ".duration=1", "duration.=1"}) {
    const std::optional<std::string> m = rejection({text});
    ASSERT_TRUE(m.has_value()) << text;
    EXPECT_TRUE(starts_with(*m, "--set " + text + ": empty key"));
  }
}

TEST(ScenarioOverrides, ValueThatIsNotValidYaml) {
  const std::optional<std::string> m = rejection({"vehicle.inertia=[0.01,0.01"});
  ASSERT_TRUE(m.has_value());
  EXPECT_TRUE(starts_with(*m, "--set vehicle.inertia=[0.01,0.01: the value is not valid YAML"));
}

TEST(ScenarioOverrides, ValueOutOfRangeNamesTheOverride) {
  const std::optional<std::string> mass = rejection({"vehicle.mass=-1"});
  ASSERT_TRUE(mass.has_value());
  EXPECT_TRUE(starts_with(*mass, "--set vehicle.mass=-1: vehicle.mass: expected a number in (0, "));
  EXPECT_TRUE(contains(*mass, "got -1"));

  const std::optional<std::string> multiple = rejection({"control_dt=0.0015"});
  ASSERT_TRUE(multiple.has_value());
  EXPECT_TRUE(starts_with(*multiple, "--set control_dt=0.0015: control_dt: expected an integer "
                                     "multiple of physics_dt"));

  const std::optional<std::string> type = rejection({"duration=long"});
  ASSERT_TRUE(type.has_value());
  EXPECT_TRUE(starts_with(*type, "--set duration=long: duration: expected a number > 0 (s), "
                                 "got 'long'"));

  // A mapping override reports its inner keys against the same --set.
  const std::optional<std::string> inner = rejection({"vehicle={mass: 2, arm_length: -1}"});
  ASSERT_TRUE(inner.has_value());
  EXPECT_TRUE(starts_with(*inner, "--set vehicle={mass: 2, arm_length: -1}: vehicle.arm_length: "
                                  "expected a number in (0, 10]"));
}

TEST(ScenarioOverrides, ConsistencyErrorCausedByAnOverrideNamesIt) {
  // physics_dt from the override makes the file's duration a non-multiple; the message names
  // the new step.
  const std::optional<std::string> m = rejection({"physics_dt=0.0007"});
  ASSERT_TRUE(m.has_value());
  EXPECT_TRUE(contains(*m, "expected an integer multiple of physics_dt = 0.0007 s")) << *m;

  const std::optional<std::string> tilt = rejection({"initial.attitude=[0.3, 0, 0]",
                                                     "envelope.max_tilt=0.2"});
  ASSERT_TRUE(tilt.has_value());
  EXPECT_TRUE(starts_with(*tilt, "--set initial.attitude=[0.3, 0, 0]: initial.attitude: expected a "
                                 "tilt within envelope.max_tilt = 0.2 rad"));
}

TEST(ScenarioOverrides, ErrorsOfFileValuesStillNameTheFileLine) {
  const std::string bad = kBase + "vehicle:\n  mass: -2\n";  // line 9
  const std::optional<std::string> m = rejection({"vehicle.arm_length=0.3"}, bad);
  ASSERT_TRUE(m.has_value());
  EXPECT_TRUE(starts_with(*m, "base.yaml:9: vehicle.mass: "));
}

TEST(ScenarioOverrides, ErrorInsideAListValueNamesTheOverride) {
  // The bad element came from the command line, not from line 1 of the file.
  const std::optional<std::string> m = rejection({"vehicle.inertia=[0.01,-1,0.02]"});
  ASSERT_TRUE(m.has_value());
  EXPECT_TRUE(starts_with(*m, "--set vehicle.inertia=[0.01,-1,0.02]: vehicle.inertia[1]: "
                              "expected a number > 0"));

  const std::optional<std::string> changes = rejection(
      {"references.z={initial: 1}", "references.z.changes=[{time: 0.5, value: 2, ramp: -1}]"});
  ASSERT_TRUE(changes.has_value());
  EXPECT_TRUE(starts_with(*changes, "--set references.z.changes=[{time: 0.5, value: 2, ramp: -1}]: "
                                    "references.z.changes[0].ramp: expected a number >= 0"));

  // Here the override names the mapping that holds the list: attributed correctly.
  const std::optional<std::string> sched =
      rejection({"references.z={initial: 1, changes: [{time: 0.5, value: 2, ramp: 1}, "
                 "{time: 1, value: 3}]}"});
  ASSERT_TRUE(sched.has_value());
  EXPECT_TRUE(starts_with(*sched, "--set references.z={initial: 1, changes: [{time: 0.5, value: 2, "
                                  "ramp: 1}, {time: 1, value: 3}]}: references.z.changes[1].time: "
                                  "expected a time >= 1.5 s"));
}

TEST(ScenarioOverrides, OverridingBelowAScalarIsAnError) {
  const std::optional<std::string> m = rejection({"duration.x=1"});
  ASSERT_TRUE(m.has_value());
  EXPECT_TRUE(starts_with(*m, "--set duration.x=1: 'duration' is not a section of keys"));

  const std::optional<std::string> deep = rejection({"initial.position.x=1"});
  ASSERT_TRUE(deep.has_value());
  EXPECT_TRUE(starts_with(*deep, "--set initial.position.x=1: 'initial.position' is not a section "
                                 "of keys"));
}

}  // namespace
