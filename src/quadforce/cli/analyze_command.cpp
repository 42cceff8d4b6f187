#include "quadforce/cli/analyze_command.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <complex>
#include <iostream>
#include <stdexcept>
#include <string>

#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/kinds/contact_analysis.hpp"
#include "quadforce/kinds/controller_registry.hpp"

namespace quadforce::cli {

namespace {

/// The correction law of the mode, as docs/analysis.md writes it.
std::string correction_law(const ContactLoopParams& p) {
  switch (p.mode) {
    case ForceControlMode::kNone: return "none (z_cmd = z_d)";
    case ForceControlMode::kForceError:
      return p.correction_sign == CorrectionSign::kLiteralEpsilon ? "z_c = Q(s) (f_e - f_d) (literal epsilon)"
                                                                  : "z_c = Q(s) (f_d - f_e)";
    case ForceControlMode::kForce:
    case ForceControlMode::kImpedanceReference: return "z_c = -Q(s) f_e";
    case ForceControlMode::kHybrid:
      return "z_cmd = z^_e + f_d/k^ + z_c, z_c = (f_d - f_e)/(b s), b = tau k_s(k^); thrust + f_d - c_v z'";
  }
  return "?";
}

std::string complex_text(std::complex<double> s) {
  if (s.imag() == 0.0) return fmt::format("{:.6g}", s.real());
  return fmt::format("{:.6g} {} {:.6g}i", s.real(), s.imag() < 0 ? "-" : "+", std::abs(s.imag()));
}

/// A number for JSON: null where it is not finite (an infinite time constant).
nlohmann::ordered_json finite_or_null(double x) {
  return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json to_json(const std::string& name, const ContactAnalysis& a) {
  const ContactLoopParams& p = a.params;
  nlohmann::ordered_json j;
  j["scenario"] = name;
  j["model"] = {{"mass_kg", p.mass_kg},
                {"stiffness_N_per_m", p.stiffness_N_per_m},
                {"damping_N_s_per_m", p.damping_N_s_per_m},
                {"altitude_kp", p.altitude.kp},
                {"altitude_ki", p.altitude.ki},
                {"altitude_kd", p.altitude.kd},
                {"derivative", p.derivative == DerivativeSource::kError ? "error" : "measurement"},
                {"motor_time_constant_s", p.motor_time_constant_s},
                {"force_control_mode", mode_name(p.mode)},
                {"correction", correction_law(p)},
                {"filter", {{"a", p.filter.a}, {"b", p.filter.b}, {"k", p.filter.k}}},
                {"control_dt_s", p.control_dt_s}};
  nlohmann::ordered_json states = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < a.state_names.size(); ++i) {
    states.push_back({{"name", a.state_names[i]}, {"unit", a.state_units[i]}});
  }
  j["states"] = states;
  nlohmann::ordered_json A = nlohmann::ordered_json::array();
  for (Eigen::Index r = 0; r < a.A.rows(); ++r) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (Eigen::Index c = 0; c < a.A.cols(); ++c) row.push_back(a.A(r, c));
    A.push_back(row);
  }
  j["A"] = A;
  nlohmann::ordered_json poles = nlohmann::ordered_json::array();
  for (const ContactPole& pole : a.poles) {
    poles.push_back({{"re_per_s", pole.s.real()},
                     {"im_rad_s", pole.s.imag()},
                     {"time_constant_s", finite_or_null(pole.time_constant_s)},
                     {"natural_frequency_rad_s", pole.natural_frequency_rad_s},
                     {"damping_ratio", pole.damping_ratio ? nlohmann::ordered_json(*pole.damping_ratio)
                                                          : nlohmann::ordered_json(nullptr)},
                     {"force_weight_s", finite_or_null(pole.force_weight_s)},
                     {"force_amplitude", pole.force_amplitude}});
  }
  j["poles"] = poles;
  j["slowest_pole"] = a.slowest;
  j["force_pole"] = a.force_dominant;
  j["force_time_constant_s"] = finite_or_null(a.force_time_constant_s);
  j["stable"] = a.stable;
  j["stability"] = stability_name(a.stability);
  j["stability_tolerance_per_s"] = finite_or_null(a.stability_tolerance_per_s);
  j["eigenvector_condition"] = finite_or_null(a.eigenvector_condition);
  nlohmann::ordered_json sampled = nlohmann::ordered_json::array();
  for (const std::complex<double>& z : a.sampled_poles) {
    sampled.push_back({{"re", z.real()}, {"im", z.imag()}, {"abs", std::abs(z)}});
  }
  j["sampled"] = {{"period_s", p.control_dt_s},
                  {"poles", sampled},
                  {"spectral_radius", a.sampled_spectral_radius},
                  {"stable", a.sampled_stable},
                  {"stability", stability_name(a.sampled_stability)},
                  {"tolerance", finite_or_null(a.sampled_tolerance)}};
  j["warnings"] = a.warnings;
  return j;
}

void print_text(const std::string& name, const ContactAnalysis& a) {
  const ContactLoopParams& p = a.params;
  fmt::print("analyze {}: the altitude/force loop linearised in contact (docs/analysis.md)\n", name);
  fmt::print("  plant      m = {:g} kg, k_e = {:g} N/m, c_e = {:g} N s/m, rotor lag {}\n",
             p.mass_kg, p.stiffness_N_per_m, p.damping_N_s_per_m,
             p.motor_time_constant_s > 0.0 ? fmt::format("{:g} s", p.motor_time_constant_s)
                                           : std::string("off"));
  fmt::print("  altitude   kp = {:g}, ki = {:g}, kd = {:g}, derivative on {}\n", p.altitude.kp,
             p.altitude.ki, p.altitude.kd,
             p.derivative == DerivativeSource::kError ? "error" : "measurement");
  if (p.mode == ForceControlMode::kNone) {
    fmt::print("  force loop none\n");
  } else if (p.mode == ForceControlMode::kHybrid) {
    fmt::print("  force loop hybrid: {}, k^ = {:g} N/m, tau = {:g} s, zeta = {:g}\n",
               correction_law(p), p.estimated_stiffness_N_per_m,
               p.hybrid.residual_time_constant_s, p.hybrid.damping_ratio);
  } else {
    fmt::print("  force loop {}: {}, Q(s) = 1/({:g} s^2 + {:g} s + {:g})\n", mode_name(p.mode),
               correction_law(p), p.filter.a, p.filter.b, p.filter.k);
  }
  std::string states;
  for (std::size_t i = 0; i < a.state_names.size(); ++i) {
    states += fmt::format("{}{} ({})", i ? ", " : "", a.state_names[i], a.state_units[i]);
  }
  fmt::print("state: {}\n", states);
  fmt::print("poles (1/s), slowest first:\n");
  for (std::size_t i = 0; i < a.poles.size(); ++i) {
    const ContactPole& pole = a.poles[i];
    std::string notes = std::isfinite(pole.time_constant_s)
                            ? fmt::format("time constant {:.4g} s", pole.time_constant_s)
                            : std::string("on the imaginary axis");
    if (pole.damping_ratio) {
      notes += fmt::format(", damping {:.3g}, natural frequency {:.4g} rad/s", *pole.damping_ratio,
                           pole.natural_frequency_rad_s);
    }
    if (i == a.force_dominant) notes += "  <- dominates the force";
    if (i == a.slowest && i != a.force_dominant) notes += "  <- slowest";
    fmt::print("  {:<28} {}\n", complex_text(pole.s), notes);
  }
  const ContactPole& force = a.poles[a.force_dominant];
  fmt::print("force time constant: {:.4g} s (pole {})\n", a.force_time_constant_s,
             complex_text(force.s));
  fmt::print("slowest pole: {} ({:.4g} s)\n", complex_text(a.poles[a.slowest].s),
             a.poles[a.slowest].time_constant_s);
  const std::string tol = fmt::format("{:.3g} 1/s", a.stability_tolerance_per_s);
  switch (a.stability) {
    case Stability::kStable:
      fmt::print("stable: yes (every Re < -{}, the tolerance of the computed poles)\n", tol);
      break;
    case Stability::kMarginal:
      fmt::print("stable: MARGINAL (a pole with |Re| <= {}, the tolerance of the computed poles: "
                 "its sign is rounding)\n", tol);
      break;
    case Stability::kUnstable:
      fmt::print("stable: NO (a pole with Re > {})\n", tol);
      break;
  }
  const char* sampled_verdict = a.sampled_stability == Stability::kStable     ? "yes"
                                : a.sampled_stability == Stability::kMarginal ? "MARGINAL"
                                                                              : "NO";
  fmt::print("sampled at control_dt = {:g} s: spectral radius {:.9g} (tolerance {:.3g}), "
             "stable: {}\n",
             p.control_dt_s, a.sampled_spectral_radius, a.sampled_tolerance, sampled_verdict);
}

}  // namespace

CLI::App* add_analyze_command(CLI::App& app, AnalyzeOptions& options) {
  CLI::App* analyze = app.add_subcommand(
      "analyze", "Poles of the altitude/force loop linearised in contact: force time constant, "
                 "damping, stability (docs/analysis.md)");
  analyze->add_option("scenario", options.scenario,
                      "Built-in scenario name (see `quadforce list`) or YAML file")
      ->required();
  analyze->add_option("--set", options.sets,
                      "Override a scenario value, e.g. --set vehicle.mass=1.2 (value as YAML)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  analyze->add_flag("--json", options.json, "Print one JSON object");
  analyze->footer(
      "Assumes contact is kept, small tilt and no saturation (thrust limits, correction limits); "
      "the filter is engaged. The sampled check holds the control law over control_dt. A pole "
      "within tol = cond(V) n eps ||A||_F of the imaginary axis (a radius within its tolerance "
      "of 1, sampled) is marginal; untrustworthy numerics are warned about on stderr "
      "(docs/analysis.md, Numerics).");
  return analyze;
}

/// analyze_contact(s), its refusals ("KEY: why", std::invalid_argument) located as the loader
/// locates its own: "FILE:LINE: KEY: why" or "--set ...: KEY: why".
ContactAnalysis analyzed(const Scenario& s, const io::ScenarioSource& source,
                         const std::vector<std::string>& sets) {
  try {
    const ContactLinearisation linearise = controller_registry().linearisation(s.controller_kind);
    if (linearise == nullptr) {
      std::string kinds;
      for (const std::string& k : controller_registry().kinds()) {
        if (controller_registry().linearisation(k) != nullptr) kinds += (kinds.empty() ? "" : ", ") + k;
      }
      throw std::invalid_argument("controller.kind: the contact analysis models the kinds that "
                                  "register a linearisation (" + kinds + "), got '" +
                                  s.controller_kind + "'");
    }
    return linearise(s);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const std::size_t colon = what.find(": ");
    const std::string key = colon == std::string::npos ? std::string() : what.substr(0, colon);
    if (key.empty() || key.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_.") !=
                           std::string::npos) {
      throw;
    }
    throw io::ScenarioError(io::scenario_key_location(source, sets, key) + ": " + what);
  }
}

int run_analyze_command(const AnalyzeOptions& options) {
  const io::ScenarioSource source = io::resolve_scenario_source(options.scenario);
  const Scenario s = io::load_scenario(source, options.sets);
  const ContactAnalysis a = analyzed(s, source, options.sets);
  for (const std::string& w : a.warnings) std::cerr << "quadforce: warning: " << w << "\n";
  if (options.json) {
    fmt::print("{}\n", to_json(s.name, a).dump(2));
  } else {
    print_text(s.name, a);
  }
  return 0;
}

}  // namespace quadforce::cli
