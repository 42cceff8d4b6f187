// The scenario loader on arbitrary text: io::load_scenario either throws io::ScenarioError or
// gives a scenario that the core accepts (tick_plan) and that survives its own round trip
// (scenario_to_yaml, loaded again, writes the same text).
#include <string>

#include "fuzz_support.hpp"
#include "quadforce/sim/scenario.hpp"
#include "quadforce/io/scenario_yaml.hpp"

using quadforce::fuzz::check;
using quadforce::fuzz::expect_only;
using quadforce::io::ScenarioError;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const quadforce::io::ScenarioSource source{"fuzz.yaml", quadforce::fuzz::text_of(data, size),
                                             "fuzz"};
  quadforce::Scenario scenario;
  if (!expect_only<ScenarioError>("load_scenario",
                                  [&] { scenario = quadforce::io::load_scenario(source); })) {
    return 0;
  }
  // A loaded scenario's periods are multiples of physics_dt: the core must not refuse them.
  expect_only<>("tick_plan after a successful load", [&] {
    check(quadforce::tick_plan(scenario.time).physics_steps > 0, "a loaded scenario has no steps");
  });
  const std::string yaml = quadforce::io::scenario_to_yaml(scenario);
  expect_only<>("load_scenario of scenario_to_yaml's text", [&] {
    const quadforce::io::ScenarioSource again{"round-trip.yaml", yaml, "round-trip"};
    check(quadforce::io::scenario_to_yaml(quadforce::io::load_scenario(again)) == yaml,
          "scenario_to_yaml, loaded again, writes another text:\n" + yaml);
  });
  return 0;
}
