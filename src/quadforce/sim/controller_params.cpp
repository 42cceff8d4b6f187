#include "quadforce/sim/controller_params.hpp"
#include "quadforce/sim/number_text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace quadforce {
namespace {

bool key_name(std::string_view name) {
  return !name.empty() && name.front() >= 'a' && name.front() <= 'z' &&
         name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") == std::string_view::npos;
}

}  // namespace

bool ControllerParam::accepts(double x) const {
  return std::isfinite(x) && (min_open ? x > min : x >= min) && (max_open ? x < max : x <= max);
}

std::string ControllerParam::expected() const {
  const bool has_min = std::isfinite(min);
  const bool has_max = std::isfinite(max);
  if (has_min && has_max) {
    return std::string("a number in ") + (min_open ? "(" : "[") + number_text(min) + ", " +
           number_text(max) + (max_open ? ")" : "]");
  }
  if (has_min) return std::string("a number ") + (min_open ? "> " : ">= ") + number_text(min);
  if (has_max) return std::string("a number ") + (max_open ? "< " : "<= ") + number_text(max);
  return "a finite number";
}

std::string controller_param_table_issue(std::string_view kind, const ControllerParamTable& table) {
  const std::string of = "controller kind '" + std::string(kind) + "': parameter ";
  for (std::size_t i = 0; i < table.size(); ++i) {
    const ControllerParam& p = table[i];
    if (!key_name(p.name)) {
      return of + "'" + p.name + "': a name is lowercase letters, digits and '_', starting with "
             "a letter";
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (table[j].name == p.name) return of + "'" + p.name + "' is declared twice";
    }
    const std::string named = of + "'" + p.name + "': ";
    if (p.unit.empty()) return named + "no unit (\"1\" for a pure number)";
    if (p.meaning.empty()) return named + "no meaning (one line for quadforce schema)";
    if (std::isnan(p.min) || std::isnan(p.max) || p.min > p.max ||
        (p.min == p.max && (p.min_open || p.max_open))) {
      return named + "the range from min = " + number_text(p.min) + " to max = " +
             number_text(p.max) + " holds no number";
    }
    if (!p.accepts(p.default_value)) {
      return named + "the default " + number_text(p.default_value) + " is not " + p.expected();
    }
  }
  return {};
}

void ControllerParamValues::set(std::string_view name, double value) {
  const auto it = std::lower_bound(values_.begin(), values_.end(), name,
                                   [](const auto& e, std::string_view n) { return e.first < n; });
  if (it != values_.end() && it->first == name) {
    it->second = value;
  } else {
    values_.emplace(it, std::string(name), value);
  }
}

const double* ControllerParamValues::find(std::string_view name) const {
  const auto it = std::lower_bound(values_.begin(), values_.end(), name,
                                   [](const auto& e, std::string_view n) { return e.first < n; });
  return it != values_.end() && it->first == name ? &it->second : nullptr;
}

double ControllerParamValues::at(std::string_view name) const {
  if (const double* v = find(name)) return *v;
  std::string held;
  for (const auto& [n, v] : values_) held += (held.empty() ? "" : ", ") + n;
  throw std::invalid_argument(
      "controller.params." + std::string(name) + ": the scenario holds no value for this "
      "parameter (it holds " + (held.empty() ? std::string("none") : held) + "); a scenario "
      "read from a file holds every parameter of its controller.kind, one made in C++ takes "
      "them from defaults_of(controller_registry().params(kind))");
}

std::optional<ControllerParamIssue> controller_params_issue(std::string_view kind,
                                                            const ControllerParamTable& table,
                                                            const ControllerParamValues& values) {
  for (const std::pair<std::string, double>& entry : values.values()) {
    const std::string& name = entry.first;  // a plain reference: lambdas may capture it
    const double value = entry.second;
    const auto p = std::find_if(table.begin(), table.end(),
                                [&](const ControllerParam& q) { return q.name == name; });
    const std::string key = "controller.params." + name;
    if (p == table.end()) {
      std::string names;
      for (const ControllerParam& q : table) names += (names.empty() ? "" : ", ") + q.name;
      return ControllerParamIssue{
          key, "not a parameter of controller kind '" + std::string(kind) + "' (its parameters: " +
                   (names.empty() ? std::string("none") : names) + ")"};
    }
    if (!p->accepts(value)) {
      return ControllerParamIssue{key, "expected " + p->expected() + " (" + p->unit + "), got " +
                                           number_text(value)};
    }
  }
  return std::nullopt;
}

ControllerParamValues defaults_of(const ControllerParamTable& table) {
  ControllerParamValues v;
  for (const ControllerParam& p : table) v.set(p.name, p.default_value);
  return v;
}

}  // namespace quadforce
