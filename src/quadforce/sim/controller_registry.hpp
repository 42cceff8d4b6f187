// The controllers a scenario can name in `controller.kind`, each with a factory that builds it
// from the scenario. The built-in kinds are registered from the start: "paper" (the paper's
// controller, eq. 3-13, the default). A program that links quadforce registers its own kinds
// before it loads scenarios; then `run`, `sweep` and `bench` (cli/cli.hpp) run them like the
// built-in ones. A kind may declare parameters of its own (sim/controller_params.hpp): the
// scenario file gives them under `controller.params`, the reader checks them against the
// kind's table, and the factory reads them with scenario.controller_params.at(name). The
// built-in "paper" kind runs in SIMD lanes in sweeps and `bench --lanes 4`;
// a registered controller runs one episode at a time.
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "quadforce/control/controller.hpp"
#include "quadforce/sim/controller_params.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce {

/// Builds a controller for a scenario; throws std::invalid_argument, with a message naming the
/// scenario key, when the scenario's parameters do not suit it.
using ControllerFactory = std::function<std::unique_ptr<Controller>(const Scenario&)>;

/// The kind the paper's controller is registered under (the default of `controller.kind`).
inline constexpr std::string_view kPaperControllerKind = "paper";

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

 private:
  struct Entry {
    std::string kind;
    std::string description;
    ControllerFactory factory;
    ControllerParamTable params;
  };
  const Entry* find(std::string_view kind) const;

  mutable std::mutex mutex_;  // add() may race with make() from a sweep's threads
  std::vector<Entry> entries_;
};

/// The process's registry: what the CLI and the scenario reader consult. Register a kind here
/// before loading scenarios that name it.
ControllerRegistry& controller_registry();

/// Registers a kind in controller_registry() (see ControllerRegistry::add).
void register_controller(std::string kind, std::string description, ControllerFactory factory);
/// Registers a kind with its parameters in controller_registry() (see ControllerRegistry::add).
void register_controller(std::string kind, std::string description, ControllerParamTable params,
                         ControllerFactory factory);

}  // namespace quadforce
