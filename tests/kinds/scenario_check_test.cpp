// check_scenario (kinds/scenario_check.hpp): the one verdict the loader, and so validate, sweep,
// tune, analyze and Python's load, give on a scenario: the time plan, the controller kind and
// the controller's own checks, each at the scenario key its value comes from.
#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "quadforce/control/paper_controller.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/kinds/scenario_check.hpp"

namespace quadforce {
namespace {

Scenario hybrid() {
  Scenario s;
  s.time = TimeSettings{1.0, 0.001, 0.001, 0.001};
  s.references.z_m = Schedule(5.0);
  s.force_control.mode = ForceControlMode::kHybrid;
  s.gains.derivative = DerivativeSource::kMeasurement;
  return s;
}

TEST(ScenarioCheck, APaperScenarioTheControllerAcceptsPasses) {
  EXPECT_FALSE(check_scenario(hybrid()).has_value());
  Scenario s;
  s.time = TimeSettings{1.0, 0.001, 0.001, 0.001};
  EXPECT_FALSE(check_scenario(s).has_value());
}

TEST(ScenarioCheck, TheControllersChecksAreAtTheirScenarioKeys) {
  const auto issue = [](Scenario s) {
    const std::optional<ScenarioIssue> i = check_scenario(s);
    return i ? i->key + ": " + i->message : std::string("none");
  };
  Scenario s = hybrid();
  s.force_control.hybrid.contact_speed_m_s = 2.0 * s.force_control.hybrid.approach_speed_m_s;
  EXPECT_EQ(issue(s).substr(0, 55), "force_control.hybrid.contact_speed: expected at most fo");
  s = hybrid();
  s.force_control.engage = EngageMode::kAlways;
  EXPECT_EQ(issue(s), "force_control.engage.mode: expected on_contact with mode hybrid (it "
                      "engages on contact only)");
  s = hybrid();
  s.gains.derivative = DerivativeSource::kError;  // lead kd/kp = 1 s = the default tau
  EXPECT_NE(issue(s).find("force_control.hybrid.residual_time_constant: expected more than"),
            std::string::npos);
  s = hybrid();
  s.gains.altitude.kp = 0.0;
  EXPECT_NE(issue(s).find("controller.altitude.kp: expected kp > 0"), std::string::npos);
  s = hybrid();
  s.time.control_dt_s = 0.0015;
  EXPECT_NE(issue(s).find("control_dt: expected a positive integer multiple of physics_dt"),
            std::string::npos);
}

TEST(ScenarioCheck, ItAgreesWithTheControllerThatRunBuilds) {
  // Whatever check_scenario passes, the registry builds; what it refuses, the constructor
  // refuses with the same text.
  Scenario s = hybrid();
  EXPECT_NO_THROW((void)controller_registry().make(s));
  s.force_control.hybrid.estimation_window_s = 0.0;
  const std::optional<ScenarioIssue> issue = check_scenario(s);
  ASSERT_TRUE(issue.has_value());
  EXPECT_EQ(issue->key, "force_control.hybrid.estimation_window");
  try {
    (void)controller_registry().make(s);
    ADD_FAILURE() << "built";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "PaperController: " + issue->key + ": " + issue->message);
  }
}

TEST(ScenarioCheck, ARegisteredKindsFactoryIsAskedAndItsKeyKept) {
  register_controller("scenario_check_heavy", "needs 2 kg", [](const Scenario& s) {
    if (s.plant.vehicle.mass_kg < 2.0) {
      throw std::invalid_argument("vehicle.mass: expected at least 2 kg for this controller");
    }
    if (s.plant.vehicle.mass_kg > 3.0) throw std::invalid_argument("too heavy");
    return std::unique_ptr<Controller>(
        std::make_unique<PaperController>(paper_controller_params(s)));
  });
  Scenario s;
  s.controller_kind = "scenario_check_heavy";
  const std::optional<ScenarioIssue> light = check_scenario(s);
  ASSERT_TRUE(light.has_value());
  EXPECT_EQ(light->key, "vehicle.mass");
  EXPECT_EQ(light->message, "expected at least 2 kg for this controller");
  s.plant.vehicle.mass_kg = 4.0;
  const std::optional<ScenarioIssue> heavy = check_scenario(s);
  ASSERT_TRUE(heavy.has_value());
  EXPECT_EQ(heavy->key, "controller.kind");  // no key in the message: at the kind
  EXPECT_EQ(heavy->message,
            "the controller 'scenario_check_heavy' refuses this scenario: too heavy");
  s.plant.vehicle.mass_kg = 2.5;
  EXPECT_FALSE(check_scenario(s).has_value());
  s.controller_kind = "nonesuch";
  EXPECT_EQ(check_scenario(s)->key, "controller.kind");
}

}  // namespace
}  // namespace quadforce
