// scenario_to_yaml writes every key: loading the text again gives an identical Scenario (every
// field equal, not within a tolerance), and the same run to the bit.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/trajectory_csv.hpp"

namespace {

using namespace quadforce;
using io::load_scenario;
using io::scenario_to_yaml;
using io::ScenarioSource;

/// Compares two scenarios field by field and names every field that differs. Doubles must be
/// equal with ==, and of the same sign (so that -0 and 0 count as different).
class FieldComparison {
 public:
  FieldComparison(const Scenario& a, const Scenario& b) {
    text("name", a.name, b.name);
    text("description", a.description, b.description);
    number("time.duration_s", a.time.duration_s, b.time.duration_s);
    number("time.physics_dt_s", a.time.physics_dt_s, b.time.physics_dt_s);
    number("time.control_dt_s", a.time.control_dt_s, b.time.control_dt_s);
    number("time.output_dt_s", a.time.output_dt_s, b.time.output_dt_s);
    number("plant.gravity_m_s2", a.plant.gravity_m_s2, b.plant.gravity_m_s2);

    const VehicleParams& va = a.plant.vehicle;
    const VehicleParams& vb = b.plant.vehicle;
    number("vehicle.mass_kg", va.mass_kg, vb.mass_kg);
    number("vehicle.arm_length_m", va.arm_length_m, vb.arm_length_m);
    vec3("vehicle.inertia_kg_m2", va.inertia_kg_m2, vb.inertia_kg_m2);
    number("vehicle.yaw_moment_coefficient_m", va.yaw_moment_coefficient_m,
           vb.yaw_moment_coefficient_m);
    vec3("vehicle.tool_offset_B_m", va.tool_offset_B_m, vb.tool_offset_B_m);
    number("vehicle.rotor.thrust_min_N", va.rotor.thrust_min_N, vb.rotor.thrust_min_N);
    number("vehicle.rotor.thrust_max_N", va.rotor.thrust_max_N, vb.rotor.thrust_max_N);
    number("vehicle.rotor.time_constant_s", va.rotor.time_constant_s, vb.rotor.time_constant_s);

    const SurfaceParams& ca = a.plant.surface;
    const SurfaceParams& cb = b.plant.surface;
    vec3("surface.point_W_m", ca.point_W_m, cb.point_W_m);
    vec3("surface.normal_W", ca.normal_W, cb.normal_W);
    number("surface.stiffness_N_per_m", ca.stiffness_N_per_m, cb.stiffness_N_per_m);
    number("surface.damping_N_s_per_m", ca.damping_N_s_per_m, cb.damping_N_s_per_m);
    number("surface.yaw_friction_coefficient_m", ca.yaw_friction_coefficient_m,
           cb.yaw_friction_coefficient_m);
    number("surface.yaw_friction_rate_scale_rad_s", ca.yaw_friction_rate_scale_rad_s,
           cb.yaw_friction_rate_scale_rad_s);

    flag("gains.derivative", a.gains.derivative == b.gains.derivative);
    pid("gains.altitude", a.gains.altitude, b.gains.altitude);
    pid("gains.roll", a.gains.roll, b.gains.roll);
    pid("gains.pitch", a.gains.pitch, b.gains.pitch);
    pid("gains.yaw", a.gains.yaw, b.gains.yaw);

    const ForceControlParams& fa = a.force_control;
    const ForceControlParams& fb = b.force_control;
    flag("force_control.mode", fa.mode == fb.mode);
    number("force_control.filter.a", fa.filter.a, fb.filter.a);
    number("force_control.filter.b", fa.filter.b, fb.filter.b);
    number("force_control.filter.k", fa.filter.k, fb.filter.k);
    flag("force_control.filter.discretisation",
         fa.filter.discretisation == fb.filter.discretisation);
    flag("force_control.correction_sign", fa.correction_sign == fb.correction_sign);
    flag("force_control.engage", fa.engage == fb.engage);
    number("force_control.engage_threshold_N", fa.engage_threshold_N, fb.engage_threshold_N);
    number("force_control.engage_time_s", fa.engage_time_s, fb.engage_time_s);
    number("force_control.correction_min_m", fa.correction_min_m, fb.correction_min_m);
    number("force_control.correction_max_m", fa.correction_max_m, fb.correction_max_m);
    number("force_control.assumed_ceiling_height_m", fa.assumed_ceiling_height_m,
           fb.assumed_ceiling_height_m);
    number("force_control.assumed_stiffness_N_per_m", fa.assumed_stiffness_N_per_m,
           fb.assumed_stiffness_N_per_m);

    schedule("references.z_m", a.references.z_m, b.references.z_m);
    schedule("references.roll_rad", a.references.roll_rad, b.references.roll_rad);
    schedule("references.pitch_rad", a.references.pitch_rad, b.references.pitch_rad);
    schedule("references.yaw_rad", a.references.yaw_rad, b.references.yaw_rad);
    schedule("references.force_N", a.references.force_N, b.references.force_N);

    vec3("initial.position_W_m", a.initial.position_W_m, b.initial.position_W_m);
    vec3("initial.velocity_W_m_s", a.initial.velocity_W_m_s, b.initial.velocity_W_m_s);
    number("initial.attitude.roll_rad", a.initial.attitude.roll_rad, b.initial.attitude.roll_rad);
    number("initial.attitude.pitch_rad", a.initial.attitude.pitch_rad,
           b.initial.attitude.pitch_rad);
    number("initial.attitude.yaw_rad", a.initial.attitude.yaw_rad, b.initial.attitude.yaw_rad);
    vec3("initial.body_rates_B_rad_s", a.initial.body_rates_B_rad_s, b.initial.body_rates_B_rad_s);

    number("envelope.max_distance_m", a.envelope.max_distance_m, b.envelope.max_distance_m);
    number("envelope.max_speed_m_s", a.envelope.max_speed_m_s, b.envelope.max_speed_m_s);
    number("envelope.max_body_rate_rad_s", a.envelope.max_body_rate_rad_s,
           b.envelope.max_body_rate_rad_s);
    number("envelope.max_tilt_rad", a.envelope.max_tilt_rad, b.envelope.max_tilt_rad);
  }

  const std::vector<std::string>& differing() const { return differing_; }
  const std::vector<std::string>& equal() const { return equal_; }
  int compared() const { return compared_; }

  std::string report() const {
    std::string s;
    for (const std::string& d : differing_) s += "  " + d + "\n";
    return s;
  }

 private:
  static bool same(double x, double y) { return x == y && std::signbit(x) == std::signbit(y); }

  void flag(const std::string& name, bool equal) {
    ++compared_;
    (equal ? equal_ : differing_).push_back(name);
  }
  void text(const std::string& name, const std::string& x, const std::string& y) {
    flag(name, x == y);
  }
  void number(const std::string& name, double x, double y) {
    flag(name, same(x, y));
  }
  void vec3(const std::string& name, const Vec3& x, const Vec3& y) {
    flag(name, same(x.x(), y.x()) && same(x.y(), y.y()) && same(x.z(), y.z()) && x == y);
  }
  void pid(const std::string& name, const PidGains& x, const PidGains& y) {
    number(name + ".kp", x.kp, y.kp);
    number(name + ".ki", x.ki, y.ki);
    number(name + ".kd", x.kd, y.kd);
    number(name + ".integral_limit", x.integral_limit, y.integral_limit);
  }
  void schedule(const std::string& name, const Schedule& x, const Schedule& y) {
    number(name + ".initial", x.initial_value(), y.initial_value());
    bool equal = x.changes().size() == y.changes().size();
    for (std::size_t i = 0; equal && i < x.changes().size(); ++i) {
      const ScheduleChange& p = x.changes()[i];
      const ScheduleChange& q = y.changes()[i];
      equal = same(p.time_s, q.time_s) && same(p.value, q.value) &&
              same(p.ramp_duration_s, q.ramp_duration_s);
    }
    flag(name + ".changes", equal);
  }

  std::vector<std::string> differing_;
  std::vector<std::string> equal_;
  int compared_ = 0;
};

/// Writes, reloads, writes again: identical Scenario and byte-identical text.
void expect_round_trip(const Scenario& original) {
  const std::string first = scenario_to_yaml(original);
  const Scenario reloaded = load_scenario(ScenarioSource{"resolved.yaml", first, "other-name"});
  const FieldComparison cmp(original, reloaded);
  EXPECT_TRUE(cmp.differing().empty()) << "fields changed by the round trip:\n"
                                       << cmp.report() << "text:\n"
                                       << first;
  EXPECT_EQ(scenario_to_yaml(reloaded), first);
}

TEST(ScenarioRoundTrip, ComparisonSeesEveryChange) {
  // The comparison itself must be able to fail: a change of one field is one difference.
  const Scenario a = load_scenario(*io::builtin_source("paper-force"));
  Scenario b = a;
  EXPECT_TRUE(FieldComparison(a, b).differing().empty());
  b.plant.vehicle.tool_offset_B_m.z() = -0.0;  // same value, other sign
  b.references.yaw_rad = Schedule(0.0, {{15.0, kPi / 2.0, 10.000000000000002}});
  const std::vector<std::string> d = FieldComparison(a, b).differing();
  EXPECT_EQ(d, (std::vector<std::string>{"vehicle.tool_offset_B_m", "references.yaw_rad.changes"}));
}

TEST(ScenarioRoundTrip, BuiltinScenarios) {
  const std::vector<io::BuiltinScenario>& builtins = io::builtin_scenarios();
  std::vector<std::string> names;
  for (const io::BuiltinScenario& b : builtins) names.push_back(b.name);
  EXPECT_EQ(names, (std::vector<std::string>{"force-robust", "paper-altitude", "paper-force",
                                             "paper-force-damped", "press-offset-tool",
                                             "take-off-and-land", "wall-press"}));
  for (const io::BuiltinScenario& b : builtins) {
    SCOPED_TRACE(b.name);
    const Scenario s = load_scenario(*io::builtin_source(b.name));
    EXPECT_EQ(s.name, b.name);
    expect_round_trip(s);
  }
}

// Every key set, each to a value other than its default; some numbers chosen for their long
// shortest representation.
const char* const kEverything = R"(name: everything-set
description: "all keys: limits, ramps, impedance mode, motor lag; # not a comment"
duration: 2.5
physics_dt: 0.0005
control_dt: 0.002
gravity: 9.80665
output:
  dt: 0.005
vehicle:
  mass: 1.234
  arm_length: 0.3
  inertia: [0.011, 0.012, 0.021]
  yaw_moment_coefficient: 0.05
  tool_offset: [0.30000000000000004, 1e-07, -0.3333333333333333]
  rotor:
    thrust_min: -0.5
    thrust_max: 7.25
    time_constant: 0.02
environment:
  surface:
    normal: [0.6, 0, -0.8]
    distance: 3.3
    stiffness: 2500.5
    damping: 12.5
    yaw_friction_coefficient: 0.003
    yaw_friction_rate_scale: 0.25
controller:
  derivative: measurement
  altitude: {kp: 25.5, ki: 0.7, kd: 9.1, integral_limit: 2.5}
  roll: {kp: 11, ki: 0.2, kd: 3.5, integral_limit: 0.3}
  pitch: {kp: 12, ki: 0.3, kd: 3.6, integral_limit: 0.4}
  yaw: {kp: 21, ki: 0.1, kd: 4.4, integral_limit: 0.5}
force_control:
  mode: impedance_reference
  filter: {a: 2.5, b: 300.0, k: 4.0, discretisation: forward_euler}
  correction_sign: literal_epsilon
  engage:
    mode: at_time
    threshold: 0.25
    time: 1.5
  correction_limits:
    min: -0.05
    max: 0.04
  assumed_ceiling:
    height: 3.31
    stiffness: 2400
references:
  z:
    initial: 1.0
    changes:
      - {time: 0.5, value: 3.0, ramp: 1.0}
      - {time: 1.5, value: 3.29}
  roll:
    initial: 0.01
    changes: [{time: 0.2, value: -0.02, ramp: 0.3}]
  pitch:
    initial: -0.015
    changes: [{time: 2.25, value: 0.015}]
  yaw:
    initial: 0.1
    changes: [{time: 0.1, value: 3.5, ramp: 2.0}]
  force:
    initial: 2.0
    changes: [{time: 1.0, value: 4.0, ramp: 0.5}, {time: 2.0, value: 1.0}]
initial:
  position: [0.1, -0.2, 0.3]
  velocity: [0.01, 0.02, -0.03]
  attitude: [0.05, -0.04, 0.3]
  body_rates: [0.001, -0.002, 0.003]
envelope:
  max_distance: 50
  max_speed: 20
  max_body_rate: 30
  max_tilt: 0.9
)";

TEST(ScenarioRoundTrip, NonDefaultValuesEverywhere) {
  const Scenario s = load_scenario(ScenarioSource{"everything.yaml", kEverything, "x"});
  // Check that the text really sets every field away from the defaults.
  const Scenario defaults = load_scenario(ScenarioSource{
      "defaults.yaml", "duration: 1\nphysics_dt: 0.001\ncontrol_dt: 0.001\nreferences: {z: 0}\n",
      "defaults"});
  const FieldComparison vs_defaults(s, defaults);
  EXPECT_EQ(vs_defaults.compared(), 71);  // the surface: point and normal
  EXPECT_EQ(vs_defaults.equal(), std::vector<std::string>{}) << "fields left at their defaults";
  EXPECT_EQ(s.force_control.mode, ForceControlMode::kImpedanceReference);
  EXPECT_EQ(s.force_control.engage, EngageMode::kAtTime);
  EXPECT_EQ(s.gains.derivative, DerivativeSource::kMeasurement);
  EXPECT_EQ(s.plant.vehicle.tool_offset_B_m.x(), 0.1 + 0.2);
  EXPECT_EQ(s.plant.vehicle.tool_offset_B_m.z(), -1.0 / 3.0);
  ASSERT_EQ(s.references.z_m.changes().size(), 2u);
  EXPECT_EQ(s.references.z_m.changes()[0].ramp_duration_s, 1.0);

  expect_round_trip(s);
}

TEST(ScenarioRoundTrip, OtherEnumValuesAndLimits) {
  const Scenario base = load_scenario(ScenarioSource{"everything.yaml", kEverything, "x"});
  for (const ForceControlMode mode : {ForceControlMode::kNone, ForceControlMode::kForce,
                                      ForceControlMode::kForceError}) {
    for (const EngageMode engage : {EngageMode::kOnContact, EngageMode::kAlways}) {
      Scenario s = base;
      s.force_control.mode = mode;
      s.force_control.engage = engage;
      s.gains.derivative = DerivativeSource::kError;
      s.force_control.correction_min_m = -std::numeric_limits<double>::infinity();
      s.gains.yaw.integral_limit = std::numeric_limits<double>::infinity();
      s.plant.vehicle.rotor.thrust_min_N = 0.0;
      expect_round_trip(s);
    }
  }
}

TEST(ScenarioRoundTrip, NumbersInTheirShortestExactForm) {
  Scenario s = load_scenario(ScenarioSource{"everything.yaml", kEverything, "x"});
  // Extreme magnitudes go where no range applies (the initial state must lie in the envelope).
  s.initial.position_W_m = Vec3(1.0 / 3.0, -2.0 / 7.0, 12.3456789);
  s.plant.vehicle.tool_offset_B_m = Vec3(1e-300, -1.7976931348623157e308, 9007199254740994.0);
  s.initial.body_rates_B_rad_s = Vec3(-0.0, 0.1 + 0.7, 5e-5);
  // A ceiling (the file's surface is inclined): its point, (0, 0, distance), is then exact.
  s.plant.surface.normal_W = Vec3(0.0, 0.0, -1.0);
  s.plant.surface.point_W_m = Vec3(0.0, 0.0, std::nextafter(3.3, 4.0));
  expect_round_trip(s);
  const std::string text = scenario_to_yaml(s);
  EXPECT_NE(text.find("0.3333333333333333"), std::string::npos) << text;
  EXPECT_NE(text.find("0.7999999999999999"), std::string::npos) << text;
}

TEST(ScenarioRoundTrip, TextThatLooksLikeOtherYaml) {
  Scenario s = load_scenario(ScenarioSource{"everything.yaml", kEverything, "x"});
  // Names are plain (letters, digits, '.', '_', '-') but may still read as other YAML.
  for (const std::string name : {"plain", "123", "1.5", "-1", "0x1F", "true", "no", "null", "Null",
                                 "-", "...", "---", ".inf", ".nan", "1e3", "_"}) {
    SCOPED_TRACE("name " + name);
    s.name = name;
    expect_round_trip(s);
  }
  s.name = "text";
  for (const std::string text : {"", "123", "true", "null", "~", "- item", "a: b", "#hash",
                                 "it's", "quote\"d", " padded ", "[list]", "{map}", "&anchor",
                                 "*alias", "!tag", "%percent", "@at", "`tick`", "| literal",
                                 "> folded", "two\nlines", "tab\there", "trailing\n",
                                 "caf\xc3\xa9 \xce\xbc"}) {
    SCOPED_TRACE("description " + text);
    s.description = text;
    expect_round_trip(s);
  }
}

TEST(ScenarioRoundTrip, NamesThatAreNotPlainAreRejected) {
  const std::string rest = "duration: 1\nphysics_dt: 0.001\ncontrol_dt: 0.001\nreferences: {z: 0}\n";
  for (const std::string name : {"a/b", "..", ".", "has space", "\"\""}) {
    SCOPED_TRACE(name);
    try {
      load_scenario(ScenarioSource{"n.yaml", "name: " + name + "\n" + rest, "n"});
      ADD_FAILURE() << "accepted the name " << name;
    } catch (const io::ScenarioError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("n.yaml:1: name: expected a name of letters", 0), 0u)
          << e.what();
    }
  }
}

/// Runs a scenario closed loop and returns the trajectory CSV text.
std::string run_csv(const Scenario& s, RunSummary* summary = nullptr) {
  const Simulator sim(s);
  PaperController commander(paper_controller_params(s));
  io::TrajectoryCsv csv;
  const RunSummary r = sim.run(commander, &csv);
  if (summary != nullptr) *summary = r;
  return csv.text();
}

TEST(ScenarioRoundTrip, ResolvedScenarioReproducesTheRunBitForBit) {
  const Scenario s = load_scenario(*io::builtin_source("paper-force"), {"duration=11"});
  RunSummary summary;
  const std::string first = run_csv(s, &summary);
  ASSERT_TRUE(summary.contact_time_s.has_value()) << "the run must reach the ceiling";
  EXPECT_GT(summary.peak_force_N, 1.0);
  EXPECT_GT(first.size(), 11000u * 100u);

  const Scenario reloaded =
      load_scenario(ScenarioSource{"scenario.yaml", scenario_to_yaml(s), "scenario"});
  const std::string second = run_csv(reloaded);
  EXPECT_TRUE(first == second) << "the reloaded scenario's trajectory differs";
}

TEST(ScenarioRoundTrip, ResolvedScenarioWithEveryFeatureReproducesTheRun) {
  // Lag, limits, impedance mode, ramps: still identical after the round trip.
  const Scenario s = load_scenario(ScenarioSource{"everything.yaml", kEverything, "x"},
                                   {"initial.position=[0, 0, 3.2]", "initial.velocity=[0, 0, 0]"});
  const std::string first = run_csv(s);
  const Scenario reloaded =
      load_scenario(ScenarioSource{"scenario.yaml", scenario_to_yaml(s), "scenario"});
  EXPECT_TRUE(first == run_csv(reloaded));
}

}  // namespace
