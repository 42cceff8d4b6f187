// sweep.yaml on arbitrary text: is_sweep_file never throws, and parse_sweep_yaml throws
// sweep::SweepError (the file) or io::ScenarioError (its base scenario) or gives a definition
// whose sweep.yaml, read again, gives the same definition.
#include <string>

#include "fuzz_support.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/sweep/sweep_file.hpp"

using quadforce::fuzz::check;
using quadforce::fuzz::expect_only;
using quadforce::io::ScenarioError;
using quadforce::sweep::SweepError;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = quadforce::fuzz::text_of(data, size);
  expect_only<>("is_sweep_file", [&] { quadforce::sweep::is_sweep_file(text); });

  quadforce::sweep::SweepDefinition d;
  if (!expect_only<SweepError, ScenarioError>(
          "parse_sweep_yaml", [&] { d = quadforce::sweep::parse_sweep_yaml(text, "fuzz/sweep.yaml"); })) {
    return 0;
  }
  expect_only<>("parse_sweep_yaml of sweep_yaml's text", [&] {
    const quadforce::Scenario base = quadforce::io::load_scenario(d.base.source(), d.base.overrides);
    const std::string again = quadforce::sweep::sweep_yaml(d, base);
    const quadforce::sweep::SweepDefinition back =
        quadforce::sweep::parse_sweep_yaml(again, "round-trip/sweep.yaml");
    check(quadforce::sweep::sweep_yaml(back, base) == again, "sweep.yaml round trip:\n" + again);
  });
  return 0;
}
