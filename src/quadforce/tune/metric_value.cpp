#include "quadforce/tune/metric_value.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace quadforce::tune {

std::span<const std::string_view> metric_names() {
  static const std::vector<std::string_view> names = [] {
    std::vector<std::string_view> all;
    for (const MetricField& f : metric_fields()) all.emplace_back(f.name);
    return all;
  }();
  return names;
}

std::optional<double> metric_value(const sweep::RunOutcome& outcome, std::string_view name) {
  for (const MetricField& f : metric_fields()) {
    if (name != f.name) continue;
    // Only a run that finished ok counts: diverged, unstable, no_contact and rejected runs make
    // the evaluation infeasible (docs/tuning.md).
    if (outcome.status != sweep::RunStatus::kOk) return std::nullopt;
    return f.value(outcome.summary);
  }
  throw std::invalid_argument("metric_value: unknown metric " + std::string(name));
}

}  // namespace quadforce::tune
