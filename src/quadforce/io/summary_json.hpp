// summary.json: the run's metrics and its time settings.
#pragma once

#include <nlohmann/json.hpp>

#include "quadforce/sim/scenario.hpp"
#include "quadforce/engine/simulator.hpp"

namespace quadforce::io {

/// Keys and units are documented in docs/outputs.md. `wall_time_s` is the only key that
/// changes from one identical run to the next.
nlohmann::ordered_json summary_json(const Scenario& scenario, const RunSummary& summary,
                                    double wall_time_s);

}  // namespace quadforce::io
