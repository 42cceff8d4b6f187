// The controller interface and registry: a registered kind runs through the same pipeline as the
// built-in paper controller, the virtual path gives the inline law's bits, and bad registrations
// and bad parameters are refused with messages that name what is wrong.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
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
  EXPECT_EQ(registry.kinds(), (std::vector<std::string>{"hover_thrust", "paper"}));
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
    ASSERT_EQ(x.control.z_cmd_m, x.references.flight.z_m);  // no force loop: z_cmd = z_ref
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
