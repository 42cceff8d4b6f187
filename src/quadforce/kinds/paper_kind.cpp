// The built-in controller kinds and what each can do. "paper": the paper's controller
// (control/paper_controller.hpp, eq. 3-13) built from the scenario's gains and force_control;
// its parameters checked without building it (PaperController::diagnose); its closed loop
// compiled into the engine (engine/compiled_law_of.hpp: inline, in SIMD lanes, from force
// set-points); its contact loop linearised by `quadforce analyze` (kinds/contact_analysis.hpp).
// Compiled with the engine's flags (-Wno-psabi): it instantiates the engine's loops.
#include <charconv>
#include <memory>
#include <string>

#include "quadforce/control/paper_controller.hpp"
#include "quadforce/engine/compiled_law_of.hpp"
#include "quadforce/kinds/contact_analysis.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/sim/number_text.hpp"

namespace quadforce {
namespace {

/// The paper's closed loop as a compiled law (engine/compiled_law_of.hpp).
struct PaperLaw {
  template <class T>
  using Coefficients = ClosedLoopCoefficients<T>;
  template <class T>
  using Memory = ClosedLoopMemory<T>;
  using Structure = ClosedLoopStructure;
  static constexpr bool kTakesForceSetpoint = true;

  /// The controller's numbers; throws std::invalid_argument as its constructor does.
  static Coefficients<double> coefficients(const Scenario& s) {
    return PaperController(paper_controller_params(s)).coefficients();
  }
  static Structure structure(const Scenario& s) {
    return closed_loop_structure(s.force_control, s.gains);
  }

  template <class L>
  [[gnu::always_inline]] static engine::LawOutput<L> update(
      const Coefficients<L>& law, const Structure& structure, Memory<L>& memory, const L& t_s,
      const SensedState<L>& m, const engine::ReferenceSignals<L>& r, double dt_s) {
    const FlightSignals<L> s{r.z_m,       r.roll_rad,          r.pitch_rad,
                             r.yaw_rad,   m.state[2],          m.state[5],
                             m.roll_rad,  m.pitch_rad,         m.yaw_rad,
                             m.roll_rate_rad_s, m.pitch_rate_rad_s, m.yaw_rate_rad_s,
                             m.cos_roll_cos_pitch};
    const PositionSignals<L> p{r.x_m,      r.y_m,      m.state[0], m.state[1],
                               m.state[3], m.state[4], m.yaw_rad};
    const ClosedLoopOutput<L> o = closed_loop_law(law, structure, memory, t_s, s, p,
                                                  &m.state[6], m.f_contact_N, r.force_N, dt_s);
    engine::LawOutput<L> out;
    for (int i = 0; i < 4; ++i) {
      out.rotor_N[i] = o.flight.rotor_forces_N[i];
      out.U[i] = o.flight.U[i];
    }
    out.z_c_m = o.force.z_c_m;
    out.z_cmd_m = o.force.z_cmd_m;
    out.engaged = o.force.engaged;
    return out;
  }
};

/// What the paper factory checks, without building the controller.
std::optional<ScenarioIssue> check_paper(const Scenario& s) {
  const PaperControllerIssue issue = PaperController::diagnose(paper_controller_params(s));
  if (!issue) return std::nullopt;
  ScenarioIssue out{issue.key, issue.text};
  // The values a relation between keys compares, which the static text cannot hold.
  const HybridForceParams& h = s.force_control.hybrid;
  if (out.key == "force_control.hybrid.contact_speed" && h.contact_speed_m_s > 0.0) {
    out.message += "; approach_speed = " + number_text(h.approach_speed_m_s) + " m/s, got " +
                   number_text(h.contact_speed_m_s) + " m/s";
  } else if (out.key == "force_control.hybrid.residual_time_constant") {
    out.message += "; kd/kp = " +
                   number_text(hybrid_derivative_lead_s(s.gains.altitude, s.gains.derivative)) +
                   " s, got " + number_text(h.residual_time_constant_s) + " s";
  }
  return out;
}

}  // namespace

void register_builtin_kinds(ControllerRegistry& registry) {
  ControllerKind paper;
  paper.name = "paper";
  paper.description =
      "the paper's controller (eq. 3-13): PID altitude and attitude, admittance force loop; "
      "runs in SIMD lanes";
  paper.factory = [](const Scenario& s) -> std::unique_ptr<Controller> {
    return std::make_unique<PaperController>(paper_controller_params(s));
  };
  paper.check = check_paper;
  paper.law = std::make_shared<const engine::CompiledLawOf<PaperLaw>>("paper");
  paper.linearisation = analyze_contact;
  registry.add(std::move(paper));
  register_geometric_kind(registry);
}

}  // namespace quadforce
