// The metrics of a run that `quadforce tune` expressions may name, read from a sweep's run
// outcome: those of quadforce::metric_fields() (sim/metrics.hpp), as summary.json and
// results.csv name them.
#pragma once

#include <optional>
#include <span>
#include <string_view>

#include "quadforce/sweep/sweep.hpp"

namespace quadforce::tune {

/// The metric names an expression may use, in the order of results.csv.
std::span<const std::string_view> metric_names();

/// The value of metric `name` for a run: nullopt when the run did not finish ok (diverged,
/// unstable, no_contact, rejected) or the metric is null for it (contact_time_s without contact, the settling
/// times when the force does not settle, ...). Throws std::invalid_argument for a name not
/// in metric_names().
std::optional<double> metric_value(const sweep::RunOutcome& outcome, std::string_view name);

}  // namespace quadforce::tune
