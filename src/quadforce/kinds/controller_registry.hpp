// The controllers a scenario can name in `controller.kind`, each with a factory that builds it
// from the scenario and what else it can do: a check of its parameters without building it, a
// law the engine compiles (engine/compiled_law.hpp: it then runs inline, in SIMD lanes, and from
// force set-points), a linearisation (`quadforce analyze`). The built-in kinds are registered
// from the start (kinds/paper_kind.cpp): "paper" (the paper's controller, eq. 3-13, the
// default), which has all of these, and "geometric" (kinds/geometric_kind.cpp: the SE(3)
// controller with the force loop along the surface normal), which has all but the last. A
// program that links quadforce registers its own kinds before it loads scenarios; then `run`,
// `sweep` and `bench` (cli/cli.hpp) run them like the built-in ones, one episode at a time
// through their virtual update. A kind may declare parameters of its own (sim/controller_params.hpp): the scenario file gives them under
// `controller.params`, the reader checks them against the kind's table, and the factory reads
// them with scenario.controller_params.at(name); sweeps and tune vary them like any key.
// Nothing outside this folder names a kind or a controller class: callers ask the registry.
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "quadforce/control/controller.hpp"
#include "quadforce/engine/compiled_law.hpp"
#include "quadforce/sim/controller_params.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce {

/// Builds a controller for a scenario; throws std::invalid_argument, with a message naming the
/// scenario key, when the scenario's parameters do not suit it.
using ControllerFactory = std::function<std::unique_ptr<Controller>(const Scenario&)>;

/// Why a scenario cannot run: the scenario key (dotted, as in docs/scenario-format.md) that the
/// failing value comes from, and what was expected ("expected ..."), without the key.
struct ScenarioIssue {
  std::string key;
  std::string message;
};

/// A kind's check of a scenario's parameters, without building the controller: the first
/// issue, or nullopt. Never throws.
using ControllerCheck = std::function<std::optional<ScenarioIssue>(const Scenario&)>;

struct ContactAnalysis;
/// A kind's linearisation of the contact loop (kinds/contact_analysis.hpp).
using ContactLinearisation = ContactAnalysis (*)(const Scenario&);

/// A registered kind: its name, one line for `quadforce schema`, its factory, and what else it
/// can do (each optional).
struct ControllerKind {
  std::string name;
  std::string description;
  ControllerFactory factory;
  /// Its own parameters (sim/controller_params.hpp): the keys controller.params.NAME of a
  /// scenario of this kind, read and checked against this table.
  ControllerParamTable params;
  ControllerCheck check;  ///< empty: check_scenario builds the controller to check
  std::shared_ptr<const CompiledLaw> law;  ///< empty: one episode at a time, virtual update
  ContactLinearisation linearisation = nullptr;  ///< empty: `analyze` refuses the kind
};

class ControllerRegistry {
 public:
  /// A registry holding the built-in kinds.
  ControllerRegistry();

  /// Registers `kind` (letters, digits, '_' and '-'); throws std::invalid_argument if the name
  /// is not such a name or is taken. `description`: one line for `quadforce schema`.
  void add(std::string kind, std::string description, ControllerFactory factory);
  /// As above, with the kind's parameters: the keys controller.params.NAME of a scenario whose
  /// controller.kind is `kind`. Throws std::invalid_argument also for a table that
  /// controller_param_table_issue() refuses.
  void add(std::string kind, std::string description, ControllerParamTable params,
           ControllerFactory factory);
  /// Registers a kind with its parameters and capabilities (a law's kind() must be its name).
  void add(ControllerKind kind);

  bool contains(std::string_view kind) const;
  /// The registered kinds, sorted.
  std::vector<std::string> kinds() const;
  std::string description(std::string_view kind) const;
  /// The parameters `kind` declares (none for an unregistered kind).
  ControllerParamTable params(std::string_view kind) const;

  /// The controller of scenario.controller_kind; throws std::invalid_argument naming the kinds
  /// when it is not registered, naming the key controller.params.NAME for a value the kind
  /// does not declare or accept (controller_params_issue; the factory is not called), or what
  /// the factory throws.
  std::unique_ptr<Controller> make(const Scenario& scenario) const;

  /// The kind's compiled law, or null (not registered, or it has none). Valid while the
  /// registry lives.
  const CompiledLaw* compiled_law(std::string_view kind) const;
  /// The kind's linearisation, or null.
  ContactLinearisation linearisation(std::string_view kind) const;
  /// The kind's own check of `scenario` (nullopt when it has none or finds nothing; the kind
  /// must be registered).
  std::optional<ScenarioIssue> check(const Scenario& scenario) const;
  /// Whether the kind has its own check (else check_scenario builds the controller).
  bool has_check(std::string_view kind) const;

  /// A whole run of `simulation`'s scenario with its kind: the compiled law inline where the
  /// kind has one, else `controller` (make()'s, for this scenario) through its virtual update.
  /// The same bits either way (tested).
  BatchRunResult simulate(const Simulator& simulation, Controller& controller,
                          SampleSink* sink) const;
  /// Whether two simulations can share SIMD lanes: the engine's conditions
  /// (Simulator::batches_with) and a compiled law whose branches both take.
  bool share_lanes(const Simulator& a, const Simulator& b) const;

 private:
  const ControllerKind* find(std::string_view kind) const;

  mutable std::mutex mutex_;  // add() may race with make() from a sweep's threads
  std::vector<ControllerKind> entries_;
};

/// The process's registry: what the CLI and the scenario reader consult. Register a kind here
/// before loading scenarios that name it.
ControllerRegistry& controller_registry();

/// Registers a kind in controller_registry() (see ControllerRegistry::add).
void register_controller(std::string kind, std::string description, ControllerFactory factory);
/// Registers a kind with its parameters in controller_registry().
void register_controller(std::string kind, std::string description, ControllerParamTable params,
                         ControllerFactory factory);

/// Registers the built-in kinds in `registry` (kinds/paper_kind.cpp): "paper", then
/// "geometric" (register_geometric_kind).
void register_builtin_kinds(ControllerRegistry& registry);
/// Registers the kind "geometric" (kinds/geometric_kind.cpp: the SE(3) controller).
void register_geometric_kind(ControllerRegistry& registry);

}  // namespace quadforce
