// sweep.yaml on arbitrary text: is_sweep_file never throws, and read_sweep_file throws
// sweep::SweepError (the file) or io::ScenarioError (its base scenario) or gives a definition
// and results record whose sweep.yaml, read again, gives the same ones.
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

  quadforce::sweep::SweepFile file;
  if (!expect_only<SweepError, ScenarioError>("read_sweep_file", [&] {
        file = quadforce::sweep::read_sweep_file(text, "fuzz/sweep.yaml");
      })) {
    return 0;
  }
  expect_only<>("read_sweep_file of sweep_yaml's text", [&] {
    const quadforce::sweep::SweepDefinition& d = file.definition;
    const quadforce::Scenario base = quadforce::io::load_scenario(d.base.source(), d.base.overrides);
    const quadforce::sweep::ResultsRecord record = file.results.value_or(quadforce::sweep::ResultsRecord{});
    const std::string again = quadforce::sweep::sweep_yaml(d, base, record);
    const quadforce::sweep::SweepFile back =
        quadforce::sweep::read_sweep_file(again, "round-trip/sweep.yaml");
    check(back.results == record, "sweep.yaml round trip of results:\n" + again);
    check(quadforce::sweep::sweep_yaml(back.definition, base, record) == again,
          "sweep.yaml round trip:\n" + again);
  });
  return 0;
}
