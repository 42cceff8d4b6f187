// Reading and writing scenarios as YAML. Strict: unknown keys, wrong types, malformed YAML,
// out-of-range or inconsistent values are errors naming the source, line, key and expectation.
// The format, with every key and unit, is documented in docs/scenario-format.md.
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "quadforce/sim/scenario.hpp"

namespace quadforce::io {

/// A bad scenario or override. what() is the whole user-facing message.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Scenario text and the name used for it in messages (a file path, or "built-in NAME").
struct ScenarioSource {
  std::string origin;
  std::string text;
  std::string default_name;  ///< scenario name when the text has no `name:` key
};

/// The number a YAML scalar's text holds, as yaml-cpp's convert<double> reads it (decimals,
/// exponents, .inf and the like), or nullopt if it holds none.
std::optional<double> yaml_number(const std::string& text);

/// Reads a file into a ScenarioSource (throws ScenarioError when it cannot be read).
ScenarioSource read_scenario_file(const std::string& path);

/// Parses, applies `key.path=value` overrides (values parsed as YAML) and validates.
Scenario load_scenario(const ScenarioSource& source, const std::vector<std::string>& overrides = {});

/// Where load_scenario(source, overrides) would say `key` (dotted) came from: "ORIGIN:LINE" of
/// the key (or of the deepest section on the way to it that the text has), "--set TEXT" when an
/// override gave it, else ORIGIN. For messages about a loaded scenario that another layer
/// refuses (`analyze`'s model), so that they read like the loader's.
std::string scenario_key_location(const ScenarioSource& source,
                                  const std::vector<std::string>& overrides,
                                  const std::string& key);

/// One scenario text parsed once, for loading many variants of it (a sweep's runs). load(o)
/// gives what load_scenario(source, overrides + o) gives, its error messages included, but
/// copies the parsed tree instead of parsing the text again, which costs several times less.
/// load() may be called from several threads at once.
class ScenarioVariants {
 public:
  /// Throws ScenarioError when the text does not parse or an override cannot be applied.
  ScenarioVariants(ScenarioSource source, std::vector<std::string> overrides);
  ~ScenarioVariants();
  ScenarioVariants(ScenarioVariants&&) noexcept;
  ScenarioVariants& operator=(ScenarioVariants&&) noexcept;

  Scenario load(const std::vector<std::string>& more_overrides) const;

 private:
  struct Parsed;
  ScenarioSource source_;
  std::vector<std::string> overrides_;
  std::unique_ptr<Parsed> parsed_;
};

/// The fully resolved scenario: every key with its value, so that loading the text again gives
/// an identical Scenario (numbers are written in their shortest exact form).
std::string scenario_to_yaml(const Scenario& scenario);

}  // namespace quadforce::io
