// `--set key.path=value` on the built-in scenarios: the input is one override string. Loading
// it throws io::ScenarioError or succeeds; ScenarioVariants (a sweep's loader, which copies a
// parsed tree) must give exactly what load_scenario gives, error message included.
#include <optional>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"

using quadforce::fuzz::check;
using quadforce::io::ScenarioError;

namespace {

/// What a load gave: the resolved YAML, or the error message.
struct Outcome {
  bool ok = false;
  std::string text;
  bool operator==(const Outcome&) const = default;
};

template <class Load>
Outcome outcome_of(const char* api, Load&& load) {
  Outcome o;
  try {
    o.text = quadforce::io::scenario_to_yaml(load());
    o.ok = true;
  } catch (const ScenarioError& e) {
    o.text = e.what();
  } catch (...) {
    quadforce::fuzz::undocumented_exception(api);
  }
  return o;
}

struct Builtin {
  quadforce::io::ScenarioSource source;
  quadforce::io::ScenarioVariants variants;
};

const std::vector<Builtin>& builtins() {
  static const std::vector<Builtin> all = [] {
    std::vector<Builtin> b;
    for (const quadforce::io::BuiltinScenario& s : quadforce::io::builtin_scenarios()) {
      quadforce::io::ScenarioSource source = *quadforce::io::builtin_source(s.name);
      b.push_back({source, quadforce::io::ScenarioVariants(source, {})});
    }
    return b;
  }();
  return all;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::string> overrides{quadforce::fuzz::text_of(data, size)};
  for (const Builtin& b : builtins()) {
    const Outcome direct = outcome_of("load_scenario with an override",
                                      [&] { return quadforce::io::load_scenario(b.source, overrides); });
    const Outcome variant = outcome_of("ScenarioVariants::load with an override",
                                       [&] { return b.variants.load(overrides); });
    check(direct == variant, b.source.origin + ": load_scenario gave\n" + direct.text +
                                 "\nbut ScenarioVariants::load gave\n" + variant.text);
  }
  return 0;
}
