// Every class of rejected scenario: load_scenario throws ScenarioError whose message starts with
// "origin:LINE: key.path: " and says what was expected.
#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

#include "quadforce/io/scenario_yaml.hpp"
#include "support/scenario_texts.hpp"
#include "support/text_assertions.hpp"

namespace {

using quadforce::io::load_scenario;
using quadforce::io::ScenarioError;
using quadforce::io::ScenarioSource;

constexpr const char* kOrigin = "cfg/test.yaml";

/// The message of the ScenarioError that loading `text` throws; nullopt if it loads (or throws
/// anything else, which is reported as a failure).
std::optional<std::string> rejection(const std::string& text) {
  return quadforce::testing_support::error_message<ScenarioError>(
      [&] { load_scenario(ScenarioSource{kOrigin, text, "test"}); });
}

using quadforce::testing_support::contains;

/// Asserts the rejection of `text`: the message begins with "origin:LINE: path: " and contains
/// each of `expected`.
void expect_rejected(const std::string& text, int line, const std::string& path,
                     const std::vector<std::string>& expected) {
  const std::optional<std::string> message = rejection(text);
  ASSERT_TRUE(message.has_value()) << "accepted:\n" << text;
  const std::string prefix = std::string(kOrigin) + ":" + std::to_string(line) + ": " + path + ": ";
  EXPECT_EQ(message->rfind(prefix, 0), 0u) << "expected the prefix '" << prefix << "' in: " << *message;
  for (const std::string& e : expected) EXPECT_TRUE(contains(*message, e));
}

const std::string& kMinimal = quadforce::testing_support::kMinimalScenario;

TEST(ScenarioRejection, MinimalScenarioIsAccepted) {
  EXPECT_FALSE(rejection(kMinimal).has_value());
  const quadforce::Scenario s = load_scenario(ScenarioSource{kOrigin, kMinimal, "fallback-name"});
  EXPECT_EQ(s.name, "fallback-name");
  EXPECT_EQ(s.time.duration_s, 1.0);
  EXPECT_EQ(s.time.output_dt_s, 0.001);  // defaults to control_dt
  EXPECT_EQ(s.references.z_m.initial_value(), 1.0);
}

TEST(ScenarioRejection, MalformedYamlNamesTheLine) {
  const std::optional<std::string> m = rejection(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001: 2\n"  // a second ':' in a plain scalar value
      "references:\n"
      "  z: 1.0\n");
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->rfind(std::string(kOrigin) + ":3: malformed YAML", 0), 0u) << *m;

  const std::optional<std::string> indented = rejection(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z: 1.0\n"
      " yaw: 0.0\n");  // neither in references nor at the top level
  ASSERT_TRUE(indented.has_value());
  EXPECT_EQ(indented->rfind(std::string(kOrigin) + ":6: malformed YAML", 0), 0u) << *indented;

  const std::optional<std::string> unclosed = rejection(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z: [1.0\n"
      "\n"
      "initial: {}\n");
  ASSERT_TRUE(unclosed.has_value());
  EXPECT_TRUE(contains(*unclosed, "malformed YAML")) << *unclosed;
  EXPECT_TRUE(contains(*unclosed, "end of sequence flow not found")) << *unclosed;
}

TEST(ScenarioRejection, UnknownTopLevelKeyListsTheKnownKeys) {
  expect_rejected(kMinimal + "duraton: 2.0\n", 6, "duraton",
                  {"unknown key 'duraton'", "the keys here are:", "duration", "physics_dt",
                   "control_dt", "vehicle", "environment", "controller", "force_control",
                   "references", "initial", "envelope", "output"});
}

TEST(ScenarioRejection, UnknownNestedKeyListsTheKeysOfItsSection) {
  expect_rejected(kMinimal +
                      "vehicle:\n"
                      "  mass: 1.0\n"
                      "  mas: 2.0\n",
                  8, "vehicle.mas",
                  {"unknown key 'mas'",
                   "the keys here are: arm_length, inertia, mass, rotor, tool_offset, "
                   "yaw_moment_coefficient"});
  expect_rejected(kMinimal +
                      "controller:\n"
                      "  altitude: {kp: 1.0, kq: 2.0}\n",
                  7, "controller.altitude.kq", {"unknown key 'kq'", "kp", "ki", "kd",
                                                "integral_limit"});
  expect_rejected(kMinimal +
                      "environment:\n"
                      "  surface:\n"
                      "    distance: 5.0\n"
                      "  floor: {distance: 0.0}\n",
                  9, "environment.floor", {"unknown key 'floor'", "surface"});
  // The old key names the new one in the list.
  expect_rejected(kMinimal +
                      "environment:\n"
                      "  ceiling:\n"
                      "    height: 5.0\n",
                  7, "environment.ceiling", {"unknown key 'ceiling'", "surface"});
  expect_rejected(kMinimal +
                      "environment:\n"
                      "  surface:\n"
                      "    height: 5.0\n",
                  8, "environment.surface.height",
                  {"unknown key 'height'", "damping, distance, friction, hunt_crossley_damping, hunt_crossley_exponent, normal, normal_law, stiffness"});
}

TEST(ScenarioRejection, DuplicateKey) {
  expect_rejected(kMinimal + "duration: 2.0\n", 6, "duration", {"duplicate key"});
  expect_rejected(kMinimal +
                      "vehicle:\n"
                      "  mass: 1.0\n"
                      "  arm_length: 0.2\n"
                      "  mass: 2.0\n",
                  9, "vehicle.mass", {"duplicate key"});
}

TEST(ScenarioRejection, StringWhereANumberIsExpected) {
  expect_rejected(
      "duration: ten\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z: 1.0\n",
      1, "duration", {"expected a number > 0 (s)", "got 'ten'"});
  expect_rejected(kMinimal +
                      "vehicle:\n"
                      "  mass: 1 kg\n",
                  7, "vehicle.mass", {"expected a number", "(kg", "got '1 kg'"});
}

TEST(ScenarioRejection, ScalarWhereAMappingIsExpected) {
  expect_rejected(kMinimal + "vehicle: 3\n", 6, "vehicle", {"expected a mapping of keys, got '3'"});
  expect_rejected(kMinimal + "environment:\n  surface: soft\n", 7, "environment.surface",
                  {"expected a mapping of keys, got 'soft'"});
}

TEST(ScenarioRejection, ListWhereAMappingIsExpected) {
  expect_rejected(kMinimal + "vehicle: [1.0, 0.25]\n", 6, "vehicle",
                  {"expected a mapping of keys, got a list"});
  expect_rejected(kMinimal +
                      "controller:\n"
                      "  roll: [10, 0, 4]\n",
                  7, "controller.roll", {"expected a mapping of keys, got a list"});
}

TEST(ScenarioRejection, MappingWhereANumberIsExpected) {
  expect_rejected(kMinimal +
                      "vehicle:\n"
                      "  mass: {value: 1.0}\n",
                  7, "vehicle.mass", {"expected a number", "got a mapping"});
  expect_rejected(kMinimal + "gravity: [9.81]\n", 6, "gravity",
                  {"expected a number >= 0 (m/s^2)", "got a list"});
}

TEST(ScenarioRejection, MissingRequiredKeys) {
  // The line is that of the mapping that lacks the key.
  expect_rejected(
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z: 1.0\n",
      1, "duration", {"missing; expected a number > 0 (s)"});
  expect_rejected(
      "duration: 1.0\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z: 1.0\n",
      1, "physics_dt", {"missing; expected a number in [1e-06, 1] (s"});
  expect_rejected(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "references:\n"
      "  z: 1.0\n",
      1, "control_dt", {"missing; expected a number > 0 (s)"});
  expect_rejected(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  yaw: 0.5\n",
      5, "references.z", {"missing; expected a number (m) or a mapping with initial and changes"});
  expect_rejected(kMinimal +
                      "force_control:\n"
                      "  mode: force\n"
                      "references_typo: 1\n",
                  8, "references_typo", {"unknown key"});
}

TEST(ScenarioRejection, MissingScheduleFields) {
  expect_rejected(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z:\n"
      "    changes: [{time: 0.5, value: 2.0}]\n",
      6, "references.z.initial", {"missing; expected a finite number (m)"});
  expect_rejected(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z:\n"
      "    initial: 1.0\n"
      "    changes:\n"
      "      - {value: 2.0}\n",
      8, "references.z.changes[0].time", {"missing; expected a number >= 0 (s)"});
}

TEST(ScenarioRejection, MassNotPositive) {
  for (const char* mass : {"0", "0.0", "-1.0"}) {
    SCOPED_TRACE(mass);
    expect_rejected(kMinimal + "vehicle:\n  mass: " + mass + "\n", 7, "vehicle.mass",
                    {"expected a number in (0, ", "(kg", std::string("got ") + mass});
  }
}

TEST(ScenarioRejection, MassImplausiblyLarge) {
  // docs/scenario-format.md: (0, 1000), "to catch values given in grams".
  expect_rejected(kMinimal + "vehicle:\n  mass: 1200\n", 7, "vehicle.mass",
                  {"expected a number in (0, 1000) (kg; a heavier value suggests grams)",
                   "got 1200"});
  expect_rejected(kMinimal + "vehicle:\n  mass: 1000\n", 7, "vehicle.mass", {"suggests grams"});
  expect_rejected(kMinimal + "vehicle:\n  mass: 1e300\n", 7, "vehicle.mass", {"suggests grams"});
  EXPECT_FALSE(rejection(kMinimal + "vehicle:\n  mass: 999.5\n").has_value());
}

TEST(ScenarioRejection, ASurfaceNormalThatIsNotAUnitVector) {
  expect_rejected(kMinimal +
                      "environment:\n"
                      "  surface:\n"
                      "    normal: [0, 0, -2]\n",
                  8, "environment.surface.normal",
                  {"expected a unit vector", "got [0, 0, -2] of norm 2"});
  expect_rejected(kMinimal +
                      "environment:\n"
                      "  surface:\n"
                      "    normal: [0, 0, 0]\n",
                  8, "environment.surface.normal", {"expected a unit vector", "of norm 0"});
  expect_rejected(kMinimal +
                      "environment:\n"
                      "  surface:\n"
                      "    normal: [0.6, 0, -0.8]\n"
                      "    distance: [5]\n",
                  9, "environment.surface.distance", {"expected a finite number (m)", "got a list"});
}

TEST(ScenarioRejection, NegativeStiffnessAndDamping) {
  expect_rejected(kMinimal +
                      "environment:\n"
                      "  surface:\n"
                      "    stiffness: -1000\n",
                  8, "environment.surface.stiffness",
                  {"expected a number >= 0 (N/m)", "got -1000"});
  expect_rejected(kMinimal +
                      "environment:\n"
                      "  surface:\n"
                      "    damping: -0.5\n",
                  8, "environment.surface.damping", {"expected a number >= 0 (N s/m)", "got -0.5"});
  expect_rejected(kMinimal +
                      "force_control:\n"
                      "  assumed_ceiling:\n"
                      "    stiffness: -1\n",
                  8, "force_control.assumed_ceiling.stiffness", {"expected a number >= 0"});
}

TEST(ScenarioRejection, TimeStepNotPositive) {
  expect_rejected(
      "duration: 1.0\n"
      "physics_dt: 0\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z: 1.0\n",
      2, "physics_dt", {"expected a number in [1e-06, 1] (s", "got 0"});
  expect_rejected(
      "duration: 1.0\n"
      "physics_dt: -0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z: 1.0\n",
      2, "physics_dt", {"expected a number in [1e-06, 1] (s", "got -0.001"});
  expect_rejected(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.0\n"
      "references:\n"
      "  z: 1.0\n",
      3, "control_dt", {"expected a number > 0 (s)", "got 0.0"});
  expect_rejected(kMinimal + "output:\n  dt: -0.01\n", 7, "output.dt",
                  {"expected a number > 0 (s)", "got -0.01"});
  expect_rejected(
      "duration: 0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z: 1.0\n",
      1, "duration", {"expected a number > 0 (s)", "got 0"});
}

TEST(ScenarioRejection, ControlDtNotAMultipleOfPhysicsDt) {
  expect_rejected(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.0025\n"
      "references:\n"
      "  z: 1.0\n",
      3, "control_dt",
      {"expected an integer multiple of physics_dt = 0.001 s", "got 0.0025 s", "2.5 steps"});
  // Shorter than the physics step: not a multiple either.
  expect_rejected(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.0005\n"
      "references:\n"
      "  z: 1.0\n",
      3, "control_dt", {"expected an integer multiple of physics_dt"});
  // Multiples that are not exact in binary are accepted.
  EXPECT_FALSE(rejection("duration: 0.3\n"
                         "physics_dt: 0.001\n"
                         "control_dt: 0.003\n"
                         "output: {dt: 0.01}\n"
                         "references:\n"
                         "  z: 1.0\n")
                   .has_value());
}

TEST(ScenarioRejection, OutputDtNotAMultipleOfPhysicsDt) {
  expect_rejected(kMinimal +
                      "output:\n"
                      "  dt: 0.0015\n",
                  7, "output.dt",
                  {"expected an integer multiple of physics_dt = 0.001 s", "got 0.0015 s"});
}

TEST(ScenarioRejection, DurationNotAMultipleOfPhysicsDt) {
  expect_rejected(
      "duration: 1.0005\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z: 1.0\n",
      1, "duration", {"expected an integer multiple of physics_dt = 0.001 s", "got 1.0005 s"});
}

TEST(ScenarioRejection, NonFiniteNumbers) {
  expect_rejected(
      "duration: .inf\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z: 1.0\n",
      1, "duration", {"expected a number > 0 (s)", "got .inf"});
  expect_rejected(kMinimal + "vehicle:\n  mass: .nan\n", 7, "vehicle.mass",
                  {"expected a number", "got .nan"});
  expect_rejected(kMinimal + "gravity: -.inf\n", 6, "gravity", {"got -.inf"});
  expect_rejected(kMinimal + "initial:\n  position: [0, .nan, 1]\n", 7, "initial.position[1]",
                  {"expected a finite number", "got .nan"});
  // A schedule value has no range but still must be finite.
  expect_rejected(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z: .inf\n",
      5, "references.z", {"expected a finite number (m)", "got .inf"});
}

TEST(ScenarioRejection, InertiaNotThreeNumbers) {
  expect_rejected(kMinimal + "vehicle:\n  inertia: [0.01, 0.01]\n", 7, "vehicle.inertia",
                  {"expected a list of 3 numbers", "got a list of 2"});
  expect_rejected(kMinimal + "vehicle:\n  inertia: 0.01\n", 7, "vehicle.inertia",
                  {"expected a list of 3 numbers", "got '0.01'"});
  expect_rejected(kMinimal + "vehicle:\n  inertia: [0.01, x, 0.02]\n", 7, "vehicle.inertia[1]",
                  {"expected a number > 0", "got 'x'"});
  expect_rejected(kMinimal + "vehicle:\n  inertia: [0.01, 0.01, 0]\n", 7, "vehicle.inertia[2]",
                  {"expected a number > 0", "got 0"});
}

TEST(ScenarioRejection, InertiaViolatingTheTriangleInequality) {
  expect_rejected(kMinimal + "vehicle:\n  inertia: [0.01, 0.01, 0.03]\n", 7, "vehicle.inertia",
                  {"triangle inequality", "got [0.01, 0.01, 0.03]"});
  expect_rejected(kMinimal + "vehicle:\n  inertia: [0.05, 0.01, 0.02]\n", 7, "vehicle.inertia",
                  {"triangle inequality"});
  // The limit case (a flat plate, Izz = Ixx + Iyy) is physical.
  EXPECT_FALSE(rejection(kMinimal + "vehicle:\n  inertia: [0.5, 0.25, 0.75]\n").has_value());
}

TEST(ScenarioRejection, ThrustMaxNotAboveThrustMin) {
  expect_rejected(kMinimal +
                      "vehicle:\n"
                      "  rotor:\n"
                      "    thrust_min: 2.0\n"
                      "    thrust_max: 2.0\n",
                  9, "vehicle.rotor.thrust_max",
                  {"expected thrust_max > thrust_min = 2 N", "got 2 N"});
  expect_rejected(kMinimal +
                      "vehicle:\n"
                      "  rotor:\n"
                      "    thrust_max: -1.0\n"
                      "    thrust_min: 0.0\n",
                  8, "vehicle.rotor.thrust_max", {"expected thrust_max > thrust_min = 0 N"});
}

TEST(ScenarioRejection, MotorTimeConstantShorterThanThePhysicsStep) {
  expect_rejected(kMinimal +
                      "vehicle:\n"
                      "  rotor:\n"
                      "    time_constant: 0.0005\n",
                  8, "vehicle.rotor.time_constant",
                  {"expected 0 (no lag) or at least physics_dt = 0.001 s", "got 0.0005 s"});
  expect_rejected(kMinimal +
                      "vehicle:\n"
                      "  rotor:\n"
                      "    time_constant: -0.01\n",
                  8, "vehicle.rotor.time_constant", {"expected a number >= 0", "got -0.01"});
  EXPECT_FALSE(rejection(kMinimal + "vehicle:\n  rotor:\n    time_constant: 0.001\n").has_value());
  EXPECT_FALSE(rejection(kMinimal + "vehicle:\n  rotor:\n    time_constant: 0\n").has_value());
}

TEST(ScenarioRejection, CorrectionLimitsMaxNotAboveMin) {
  expect_rejected(kMinimal +
                      "force_control:\n"
                      "  correction_limits:\n"
                      "    min: 0.1\n"
                      "    max: 0.1\n",
                  9, "force_control.correction_limits.max",
                  {"expected max > min = 0.1 m", "got 0.1 m"});
  expect_rejected(kMinimal +
                      "force_control:\n"
                      "  correction_limits: {min: 0.2, max: -0.2}\n",
                  7, "force_control.correction_limits.max", {"expected max > min = 0.2 m"});
}

TEST(ScenarioRejection, AnUnregisteredControllerKindListsTheRegisteredOnes) {
  expect_rejected(kMinimal + "controller:\n  kind: pid_plus\n", 7, "controller.kind",
                  {"paper", "pid_plus"});
}

TEST(ScenarioRejection, UnknownEnumValueListsTheAllowedValues) {
  expect_rejected(kMinimal + "force_control:\n  mode: foo\n", 7, "force_control.mode",
                  {"expected one of none, force, force_error, impedance_reference", "got 'foo'"});
  expect_rejected(kMinimal + "controller:\n  derivative: foo\n", 7, "controller.derivative",
                  {"expected one of error, measurement", "got 'foo'"});
  expect_rejected(kMinimal +
                      "force_control:\n"
                      "  engage:\n"
                      "    mode: foo\n",
                  8, "force_control.engage.mode",
                  {"expected one of on_contact, at_time, always", "got 'foo'"});
  // Enum names are exact: no case folding, and not a list.
  expect_rejected(kMinimal + "force_control:\n  mode: Force\n", 7, "force_control.mode",
                  {"got 'Force'"});
  expect_rejected(kMinimal + "force_control:\n  mode: [force]\n", 7, "force_control.mode",
                  {"expected one of", "got a list"});
}

TEST(ScenarioRejection, ScheduleChangesOutOfOrder) {
  expect_rejected(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z:\n"
      "    initial: 1.0\n"
      "    changes:\n"
      "      - {time: 5.0, value: 2.0}\n"
      "      - {time: 3.0, value: 1.5}\n",
      9, "references.z.changes[1].time", {"expected a time >= 5 s", "got 3"});
}

TEST(ScenarioRejection, ScheduleChangeOverlappingARamp) {
  expect_rejected(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z: 1.0\n"
      "  yaw:\n"
      "    initial: 0.0\n"
      "    changes:\n"
      "      - {time: 2.0, value: 1.0, ramp: 3.0}\n"
      "      - {time: 4.0, value: 0.0}\n",
      10, "references.yaw.changes[1].time",
      {"expected a time >= 5 s", "after the previous ramp ends", "got 4"});
  // Starting exactly when the previous ramp ends is fine.
  EXPECT_FALSE(rejection("duration: 1.0\n"
                         "physics_dt: 0.001\n"
                         "control_dt: 0.001\n"
                         "references:\n"
                         "  z: 1.0\n"
                         "  yaw:\n"
                         "    initial: 0.0\n"
                         "    changes:\n"
                         "      - {time: 2.0, value: 1.0, ramp: 3.0}\n"
                         "      - {time: 5.0, value: 0.0}\n")
                   .has_value());
}

TEST(ScenarioRejection, TwoStepsAtTheSameTimeAreAllowed) {
  const quadforce::Scenario s = load_scenario(ScenarioSource{
      kOrigin,
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z:\n"
      "    initial: 1.0\n"
      "    changes: [{time: 0.5, value: 2.0}, {time: 0.5, value: 3.0}]\n",
      "t"});
  EXPECT_EQ(s.references.z_m(0.5), 3.0);  // the later entry wins
}

TEST(ScenarioRejection, NegativeRampAndNegativeChangeTime) {
  expect_rejected(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z:\n"
      "    initial: 1.0\n"
      "    changes:\n"
      "      - {time: 0.5, value: 2.0, ramp: -1.0}\n",
      8, "references.z.changes[0].ramp", {"expected a number >= 0 (s)", "got -1.0"});
  expect_rejected(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z:\n"
      "    initial: 1.0\n"
      "    changes:\n"
      "      - {time: -0.5, value: 2.0}\n",
      8, "references.z.changes[0].time", {"expected a number >= 0 (s)", "got -0.5"});
  expect_rejected(
      "duration: 1.0\n"
      "physics_dt: 0.001\n"
      "control_dt: 0.001\n"
      "references:\n"
      "  z:\n"
      "    initial: 1.0\n"
      "    changes: {time: 0.5, value: 2.0}\n",
      7, "references.z.changes", {"expected a list of {time, value, ramp}", "got a mapping"});
}

TEST(ScenarioRejection, ImpedanceReferenceNeedsPositiveFilterStiffness) {
  expect_rejected(kMinimal +
                      "force_control:\n"
                      "  mode: impedance_reference\n"
                      "  filter:\n"
                      "    a: 1.0\n"
                      "    k: 0\n",
                  10, "force_control.filter.k",
                  {"expected k > 0 with mode impedance_reference"});
  expect_rejected(kMinimal +
                      "force_control:\n"
                      "  mode: impedance_reference\n"
                      "  assumed_ceiling:\n"
                      "    stiffness: 0\n",
                  9, "force_control.assumed_ceiling.stiffness",
                  {"expected a stiffness > 0 with mode impedance_reference"});
  // k = 0 is a valid filter for the other modes.
  EXPECT_FALSE(rejection(kMinimal + "force_control:\n  mode: force_error\n  filter: {k: 0}\n")
                   .has_value());
}

TEST(ScenarioRejection, InitialAttitudeBeyondTheTiltEnvelope) {
  expect_rejected(kMinimal +
                      "initial:\n"
                      "  attitude: [1.5, 0.0, 0.0]\n",
                  7, "initial.attitude",
                  {"expected a tilt within envelope.max_tilt = 1.3962634015954636 rad"});
  expect_rejected(kMinimal +
                      "envelope:\n"
                      "  max_tilt: 0.2\n"
                      "initial:\n"
                      "  attitude: [0.0, 0.25, 3.0]\n",
                  9, "initial.attitude", {"expected a tilt within envelope.max_tilt = 0.2 rad"});
  // Yaw is not tilt.
  EXPECT_FALSE(rejection(kMinimal + "initial:\n  attitude: [0.0, 0.0, 3.0]\n").has_value());
}

TEST(ScenarioRejection, EnvelopeOutOfRange) {
  expect_rejected(kMinimal + "envelope:\n  max_tilt: 1.6\n", 7, "envelope.max_tilt",
                  {"expected a number in (0, 1.57", "got 1.6"});
  expect_rejected(kMinimal + "envelope:\n  max_speed: 0\n", 7, "envelope.max_speed",
                  {"expected a number > 0 (m/s)"});
}

TEST(ScenarioRejection, EmptyFile) {
  for (const char* text : {"", "\n\n", "# only a comment\n", "~\n"}) {
    SCOPED_TRACE(text);
    const std::optional<std::string> m = rejection(text);
    ASSERT_TRUE(m.has_value());
    EXPECT_EQ(m->rfind(std::string(kOrigin) + ": empty", 0), 0u) << *m;
    EXPECT_TRUE(contains(*m, "expected a mapping of scenario keys"));
  }
}

TEST(ScenarioRejection, TopLevelNotAMapping) {
  const std::optional<std::string> list = rejection("# a list\n- duration: 1.0\n- physics_dt: 0.001\n");
  ASSERT_TRUE(list.has_value());
  EXPECT_EQ(list->rfind(std::string(kOrigin) + ":2: ", 0), 0u) << *list;
  EXPECT_TRUE(contains(*list, "expected a mapping of scenario keys at the top level, got a list"));

  const std::optional<std::string> scalar = rejection("paper-force\n");
  ASSERT_TRUE(scalar.has_value());
  EXPECT_EQ(scalar->rfind(std::string(kOrigin) + ":1: ", 0), 0u) << *scalar;
  EXPECT_TRUE(contains(*scalar, "got 'paper-force'"));
}

TEST(ScenarioRejection, WrongTypeForText) {
  expect_rejected(kMinimal + "name: [a, b]\n", 6, "name", {"expected a string, got a list"});
  expect_rejected(kMinimal + "description: {x: 1}\n", 6, "description",
                  {"expected a string, got a mapping"});
}

TEST(ScenarioRejection, ReadScenarioFileOfAMissingFile) {
  try {
    quadforce::io::read_scenario_file("/nonexistent/dir/none.yaml");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_TRUE(contains(e.what(), "/nonexistent/dir/none.yaml: cannot read"));
  }
}

}  // namespace
