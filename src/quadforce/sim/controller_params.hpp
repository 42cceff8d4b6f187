// The parameters of a registered controller kind (kinds/controller_registry.hpp): the table a kind
// declares (each parameter's name, unit, default, accepted range and meaning) and the values a
// scenario holds for them (YAML `controller.params`, docs/scenario-format.md#controller). Plain
// data; the io layer reads, writes and prints them from the table.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace quadforce {

/// One parameter of a controller kind: the key `controller.params.NAME` of a scenario.
struct ControllerParam {
  /// Lowercase letters, digits and '_', starting with a letter (as every scenario key).
  std::string name;
  /// SI unit ("N", "m/s", ...); "1" for a pure number.
  std::string unit;
  /// What an absent key gives; within the range.
  double default_value = 0.0;
  /// The accepted interval [min, max] (open at an end whose flag is set); ±inf for no bound.
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;
  bool max_open = false;
  /// One line: what the parameter does (`quadforce schema`, the docs' tables).
  std::string meaning;

  /// Whether x is finite and in the accepted interval.
  bool accepts(double x) const;
  /// "a number in [0, 2]", "a number > 0", "a finite number" (as the scenario reader says it).
  std::string expected() const;
};

/// The parameters of a kind, in the order `quadforce schema` lists them.
using ControllerParamTable = std::vector<ControllerParam>;

/// Why `table` cannot be registered (a name that is not a key name or is repeated, no unit or
/// meaning, an empty or NaN interval, a default outside it), or empty if it can. `kind` names it
/// in the message.
std::string controller_param_table_issue(std::string_view kind, const ControllerParamTable& table);

/// A scenario's values of its kind's parameters, by name (sorted). A scenario read from a file
/// holds every parameter of its `controller.kind`, each at its file or --set value or its
/// default; one made in C++ holds what it is given (defaults_of() gives the defaults).
class ControllerParamValues {
 public:
  /// Sets (or replaces) the value of `name`.
  void set(std::string_view name, double value);
  /// The value of `name`, or nullptr if the scenario holds none.
  const double* find(std::string_view name) const;
  /// The value of `name`, for a kind's factory. Throws std::invalid_argument
  /// "controller.params.NAME: ..." (a message that names the scenario key, which the registry
  /// and the scenario reader report at its place) if the scenario holds no value for it.
  double at(std::string_view name) const;

  bool empty() const { return values_.empty(); }
  /// (name, value) pairs sorted by name.
  const std::vector<std::pair<std::string, double>>& values() const { return values_; }

  bool operator==(const ControllerParamValues&) const = default;

 private:
  std::vector<std::pair<std::string, double>> values_;
};

/// A value that does not fit its kind's table: the scenario key ("controller.params.NAME") and
/// what was expected, without the key.
struct ControllerParamIssue {
  std::string key;
  std::string message;
};

/// The first value of `values` whose name `table` (the parameters of `kind`) does not declare,
/// or that it does not accept; nullopt if all fit. An absent value is no issue here.
std::optional<ControllerParamIssue> controller_params_issue(std::string_view kind,
                                                            const ControllerParamTable& table,
                                                            const ControllerParamValues& values);

/// Every parameter of `table` at its default.
ControllerParamValues defaults_of(const ControllerParamTable& table);

}  // namespace quadforce
