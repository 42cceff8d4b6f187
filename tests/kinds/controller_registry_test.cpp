// The controller interface and registry: a registered kind runs through the same pipeline as the
// built-in paper controller, the virtual path gives the inline law's bits, and bad registrations
// and bad parameters are refused with messages that name what is wrong.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/engine/simulator.hpp"

namespace quadforce {
namespace {

/// 1 s in contact with the ceiling from just below it, the force loop on (the paper-force
/// settings): every stage of the pipeline runs, contact and engagement included.
Scenario pressing_scenario() {
  Scenario s;
  s.name = "pressing";
  s.time = TimeSettings{1.0, 0.001, 0.001, 0.001};
  s.initial.position_W_m = Vec3(0.0, 0.0, 4.999);
  s.initial.velocity_W_m_s = Vec3(0.0, 0.0, 0.05);
  s.references.z_m = Schedule(5.02);
  s.references.force_N = Schedule(5.0);
  s.references.yaw_rad = Schedule(0.0, {{0.1, 0.5, 0.2}});
  s.force_control.mode = ForceControlMode::kForceError;
  return s;
}

struct Recorder final : SampleSink {
  std::vector<Sample> samples;
  void on_sample(const Sample& s) override { samples.push_back(s); }
};

/// The paper's controller hidden behind another class: the simulator cannot inline its law and
/// goes through the virtual update with a ControllerInput, as for any user controller.
class WrappedPaper final : public Controller {
 public:
  explicit WrappedPaper(const Scenario& s) : paper_(paper_controller_params(s)) {}
  void reset() noexcept override { paper_.reset(); }
  void update(const ControllerInput& in, double dt_s, ControllerOutput& out) noexcept override {
    paper_.update(in, dt_s, out);
  }

 private:
  PaperController paper_;
};

std::vector<std::uint64_t> bits(const std::vector<Sample>& samples) {
  std::vector<std::uint64_t> b;
  for (const Sample& s : samples) {
    for (int i = 0; i < 3; ++i) {
      b.push_back(std::bit_cast<std::uint64_t>(s.state.p_W_m[i]));
      b.push_back(std::bit_cast<std::uint64_t>(s.state.w_B_rad_s[i]));
    }
    for (int i = 0; i < 4; ++i) {
      b.push_back(std::bit_cast<std::uint64_t>(s.control.rotor_thrust_N[i]));
      b.push_back(std::bit_cast<std::uint64_t>(s.control.U[i]));
    }
    b.push_back(std::bit_cast<std::uint64_t>(s.control.z_cmd_m));
    b.push_back(std::bit_cast<std::uint64_t>(s.contact.normal_force_N));
  }
  return b;
}

TEST(ControllerRegistry, ThePaperKindIsBuiltInAndIsThePaperController) {
  ControllerRegistry registry;
  EXPECT_TRUE(registry.contains("paper"));
  const Scenario s = pressing_scenario();
  EXPECT_EQ(s.controller_kind, "paper");  // the default
  const std::unique_ptr<Controller> c = registry.make(s);
  EXPECT_NE(dynamic_cast<PaperController*>(c.get()), nullptr);
}

TEST(ControllerRegistry, AControllerThroughTheVirtualPathGivesTheInlineLawsBits) {
  const Scenario s = pressing_scenario();
  Recorder inline_run, virtual_run;
  PaperController paper(paper_controller_params(s));
  const RunSummary a = Simulator(s).run(paper, &inline_run);
  WrappedPaper wrapped(s);
  const RunSummary b = Simulator(s).run(wrapped, &virtual_run);
  ASSERT_TRUE(a.contact_time_s.has_value());
  EXPECT_EQ(a.contact_time_s, b.contact_time_s);
  EXPECT_EQ(bits(inline_run.samples), bits(virtual_run.samples));
  // The force loop engaged in both: the pipeline handed the measured force to the controller.
  EXPECT_TRUE(virtual_run.samples.back().control.force_control_engaged);
}

/// Holds the hover thrust m g / 4 on each rotor: a free-flying vehicle at rest stays at rest.
class HoverThrust final : public Controller {
 public:
  explicit HoverThrust(const Scenario& s)
      : thrust_N_(s.plant.vehicle.mass_kg * s.plant.gravity_m_s2 / 4.0) {}
  void reset() noexcept override {}
  void update(const ControllerInput&, double, ControllerOutput& out) noexcept override {
    for (double& f : out.rotor_thrust_N) f = thrust_N_;
  }

 private:
  double thrust_N_;
};

TEST(ControllerRegistry, ARegisteredKindRunsAndItsUnsetSignalsShowTheCommandsWrench) {
  ControllerRegistry registry;
  registry.add("hover_thrust", "m g / 4 on each rotor",
               [](const Scenario& s) { return std::make_unique<HoverThrust>(s); });
  EXPECT_EQ(registry.kinds(), (std::vector<std::string>{"geometric", "hover_thrust", "paper"}));
  Scenario s = pressing_scenario();
  s.controller_kind = "hover_thrust";
  s.initial.position_W_m = Vec3(0.0, 0.0, 1.0);  // far from the ceiling, at rest
  s.initial.velocity_W_m_s = Vec3::Zero();
  const std::unique_ptr<Controller> c = registry.make(s);
  Recorder rec;
  Simulator(s).run(*c, &rec);
  for (const Sample& x : rec.samples) {
    ASSERT_NEAR(x.state.p_W_m.z(), 1.0, 1e-12) << "t = " << x.t_s;  // the hover equilibrium
    // U was left unset: the trajectory shows the wrench of the commands, u_T = m g.
    ASSERT_NEAR(x.control.U[0], s.plant.vehicle.mass_kg * s.plant.gravity_m_s2, 1e-12);
    ASSERT_EQ(x.control.U[1], 0.0);
    ASSERT_EQ(x.control.z_c_m, 0.0);
    ASSERT_EQ(x.control.z_cmd_m, x.references.z_m);  // no force loop: z_cmd = z_ref
  }
}

TEST(ControllerRegistry, RefusesTakenAndMalformedKindsAndNamesTheKindsOfAnUnknownOne) {
  ControllerRegistry registry;
  const ControllerFactory factory = [](const Scenario& s) {
    return std::make_unique<HoverThrust>(s);
  };
  EXPECT_THROW(registry.add("paper", "", factory), std::invalid_argument);
  EXPECT_THROW(registry.add("with space", "", factory), std::invalid_argument);
  EXPECT_THROW(registry.add("", "", factory), std::invalid_argument);
  EXPECT_THROW(registry.add("no_factory", "", nullptr), std::invalid_argument);
  Scenario s = pressing_scenario();
  s.controller_kind = "nonesuch";
  try {
    registry.make(s);
    FAIL() << "an unknown kind was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("controller.kind"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'nonesuch'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("paper"), std::string::npos) << e.what();
  }
}

/// The message of the std::invalid_argument that registering `params` throws, or "" if none.
std::string add_refusal(const ControllerParamTable& params) {
  ControllerRegistry registry;
  try {
    registry.add("with_params", "", params,
                 [](const Scenario& s) { return std::make_unique<HoverThrust>(s); });
  } catch (const std::invalid_argument& e) {
    EXPECT_FALSE(registry.contains("with_params")) << "a refused kind was registered";
    return e.what();
  }
  return "";
}

ControllerParam gain_param() {
  return {.name = "gain", .unit = "1", .default_value = 1.0, .min = 0.0, .max = 2.0,
          .meaning = "a gain"};
}

TEST(ControllerRegistry, AKindsParameterTableIsKeptAndTheThreeArgumentFormHasNone) {
  ControllerRegistry registry;
  const ControllerFactory factory = [](const Scenario& s) {
    return std::make_unique<HoverThrust>(s);
  };
  registry.add("plain", "no parameters", factory);
  ControllerParam second = gain_param();
  second.name = "lag";
  second.unit = "s";
  second.min_open = true;
  second.default_value = 0.1;
  registry.add("tuned", "two parameters", {gain_param(), second}, factory);
  EXPECT_TRUE(registry.params("plain").empty());
  EXPECT_TRUE(registry.params("paper").empty());
  EXPECT_TRUE(registry.params("nonesuch").empty());
  const ControllerParamTable t = registry.params("tuned");
  ASSERT_EQ(t.size(), 2U);
  EXPECT_EQ(t[0].name, "gain");  // in the order declared
  EXPECT_EQ(t[1].name, "lag");
  EXPECT_EQ(t[1].unit, "s");
  const ControllerParamValues d = defaults_of(t);
  EXPECT_EQ(d.at("gain"), 1.0);
  EXPECT_EQ(d.at("lag"), 0.1);
}

TEST(ControllerRegistry, RefusesAParameterTableThatCannotBeScenarioKeys) {
  EXPECT_EQ(add_refusal({gain_param()}), "");
  ControllerParam p = gain_param();
  p.name = "Gain";
  EXPECT_EQ(add_refusal({p}), "ControllerRegistry::add: controller kind 'with_params': parameter "
                              "'Gain': a name is lowercase letters, digits and '_', starting "
                              "with a letter");
  p.name = "a.b";
  EXPECT_NE(add_refusal({p}), "");
  p.name = "";
  EXPECT_NE(add_refusal({p}), "");
  EXPECT_EQ(add_refusal({gain_param(), gain_param()}),
            "ControllerRegistry::add: controller kind 'with_params': parameter 'gain' is "
            "declared twice");
  p = gain_param();
  p.unit = "";
  EXPECT_EQ(add_refusal({p}), "ControllerRegistry::add: controller kind 'with_params': parameter "
                              "'gain': no unit (\"1\" for a pure number)");
  p = gain_param();
  p.meaning = "";
  EXPECT_NE(add_refusal({p}), "");
  p = gain_param();
  p.default_value = 3.0;
  EXPECT_EQ(add_refusal({p}), "ControllerRegistry::add: controller kind 'with_params': parameter "
                              "'gain': the default 3 is not a number in [0, 2]");
  p.default_value = 0.0;
  p.min_open = true;
  EXPECT_EQ(add_refusal({p}), "ControllerRegistry::add: controller kind 'with_params': parameter "
                              "'gain': the default 0 is not a number in (0, 2]");
  p = gain_param();
  p.min = 3.0;
  EXPECT_NE(add_refusal({p}), "");  // min > max
  p = gain_param();
  p.max = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(add_refusal({p}), "");
  p = gain_param();
  p.default_value = std::numeric_limits<double>::infinity();
  p.max = std::numeric_limits<double>::infinity();
  EXPECT_NE(add_refusal({p}), "");  // a default is finite
}

TEST(ControllerParamValues, AreSortedByNameAndAtNamesTheKeyOfAnAbsentOne) {
  ControllerParamValues v;
  v.set("zeta", 3.0);
  v.set("alpha", 1.0);
  v.set("mid", 2.0);
  v.set("alpha", 1.5);  // replaces
  ASSERT_EQ(v.values().size(), 3U);
  EXPECT_EQ(v.values()[0], (std::pair<std::string, double>{"alpha", 1.5}));
  EXPECT_EQ(v.values()[1].first, "mid");
  EXPECT_EQ(v.values()[2].first, "zeta");
  EXPECT_EQ(v.at("mid"), 2.0);
  EXPECT_EQ(v.find("nope"), nullptr);
  try {
    (void)v.at("nope");
    FAIL() << "an absent value was given";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("controller.params.nope: the scenario holds no value "
                                          "for this parameter (it holds alpha, mid, zeta)", 0),
              0U)
        << e.what();
  }
}

TEST(ControllerRegistry, MakeRefusesValuesOutsideTheKindsTableAtTheirKey) {
  ControllerRegistry registry;
  int built = 0;
  registry.add("tuned", "", {gain_param()}, [&built](const Scenario& s) {
    ++built;
    (void)s.controller_params.at("gain");
    return std::make_unique<HoverThrust>(s);
  });
  Scenario s = pressing_scenario();
  s.controller_kind = "tuned";
  s.controller_params.set("gain", 1.5);
  EXPECT_NE(registry.make(s), nullptr);
  EXPECT_EQ(built, 1);
  const auto refusal = [&](const Scenario& x) {
    try {
      (void)registry.make(x);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(built)");
  };
  s.controller_params.set("gain", 2.5);
  EXPECT_EQ(refusal(s), "controller.params.gain: expected a number in [0, 2] (1), got 2.5");
  s.controller_params.set("gain", std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(refusal(s), "controller.params.gain: expected a number in [0, 2] (1), got nan");
  s.controller_params = ControllerParamValues{};
  s.controller_params.set("gain", 1.0);
  s.controller_params.set("other", 1.0);
  EXPECT_EQ(refusal(s), "controller.params.other: not a parameter of controller kind 'tuned' (its "
                        "parameters: gain)");
  EXPECT_EQ(built, 1);  // the factory saw none of them
  s.controller_params = ControllerParamValues{};
  EXPECT_EQ(refusal(s).rfind("controller.params.gain: the scenario holds no value", 0), 0U);
}

TEST(PaperController, CreateReportsBadParametersWithoutThrowing) {
  PaperControllerParams p = paper_controller_params(pressing_scenario());
  const PaperControllerOrError good = PaperController::create(p);
  ASSERT_TRUE(good.controller.has_value());
  EXPECT_EQ(good.error, nullptr);

  p.force_control.filter.a = 0.0;
  const PaperControllerOrError bad = PaperController::create(p);
  EXPECT_FALSE(bad.controller.has_value());
  ASSERT_NE(bad.error, nullptr);
  EXPECT_NE(std::string(bad.error).find("filter.a"), std::string::npos) << bad.error;
  EXPECT_THROW(PaperController{p}, std::invalid_argument);  // the throwing constructor agrees

  p = paper_controller_params(pressing_scenario());
  p.control_dt_s = 0.0;
  EXPECT_NE(PaperController::check(p), nullptr);
  p = paper_controller_params(pressing_scenario());
  p.model.mass_kg = -1.0;
  EXPECT_NE(std::string(PaperController::check(p)).find("mass"), std::string::npos);
}

TEST(PaperController, TheCreatedControllerIsTheConstructedOne) {
  const PaperControllerParams p = paper_controller_params(pressing_scenario());
  PaperControllerOrError created = PaperController::create(p);
  ASSERT_TRUE(created.controller.has_value());
  PaperController constructed(p);
  ControllerInput in;
  in.p_W_m[2] = 4.995;
  in.z_ref_m = 5.02;
  in.f_desired_N = 5.0;
  in.f_contact_N = 3.0;
  ControllerOutput a, b;
  for (int k = 0; k < 100; ++k) {
    in.t_s = 1e-3 * k;
    created.controller->update(in, 1e-3, a);
    constructed.update(in, 1e-3, b);
    for (int i = 0; i < 4; ++i) ASSERT_EQ(a.rotor_thrust_N[i], b.rotor_thrust_N[i]);
  }
  EXPECT_TRUE(a.force_control_engaged);
}

}  // namespace
}  // namespace quadforce
