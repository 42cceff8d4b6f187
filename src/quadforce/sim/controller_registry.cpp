#include "quadforce/sim/controller_registry.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "quadforce/sim/paper_controller_params.hpp"

namespace quadforce {

ControllerRegistry::ControllerRegistry() {
  entries_.push_back({std::string(kPaperControllerKind),
                      "the paper's controller (eq. 3-13): PID altitude and attitude, admittance "
                      "force loop; runs in SIMD lanes",
                      [](const Scenario& s) -> std::unique_ptr<Controller> {
                        return std::make_unique<PaperController>(paper_controller_params(s));
                      },
                      ControllerParamTable{}});
}

const ControllerRegistry::Entry* ControllerRegistry::find(std::string_view kind) const {
  for (const Entry& e : entries_) {
    if (e.kind == kind) return &e;
  }
  return nullptr;
}

void ControllerRegistry::add(std::string kind, std::string description,
                             ControllerFactory factory) {
  add(std::move(kind), std::move(description), ControllerParamTable{}, std::move(factory));
}

void ControllerRegistry::add(std::string kind, std::string description,
                             ControllerParamTable params, ControllerFactory factory) {
  const bool plain = !kind.empty() && kind.find_first_not_of(
                                          "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                          "0123456789_-") == std::string::npos;
  if (!plain) {
    throw std::invalid_argument("ControllerRegistry::add: a kind is letters, digits, '_' or "
                                "'-', got '" + kind + "'");
  }
  if (!factory) throw std::invalid_argument("ControllerRegistry::add: no factory for '" + kind + "'");
  if (const std::string issue = controller_param_table_issue(kind, params); !issue.empty()) {
    throw std::invalid_argument("ControllerRegistry::add: " + issue);
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  if (find(kind) != nullptr) {
    throw std::invalid_argument("ControllerRegistry::add: controller kind '" + kind +
                                "' is already registered");
  }
  entries_.push_back({std::move(kind), std::move(description), std::move(factory),
                      std::move(params)});
}

bool ControllerRegistry::contains(std::string_view kind) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return find(kind) != nullptr;
}

std::vector<std::string> ControllerRegistry::kinds() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> names;
  for (const Entry& e : entries_) names.push_back(e.kind);
  std::sort(names.begin(), names.end());
  return names;
}

std::string ControllerRegistry::description(std::string_view kind) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const Entry* e = find(kind);
  return e != nullptr ? e->description : std::string();
}

ControllerParamTable ControllerRegistry::params(std::string_view kind) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const Entry* e = find(kind);
  return e != nullptr ? e->params : ControllerParamTable{};
}

std::unique_ptr<Controller> ControllerRegistry::make(const Scenario& scenario) const {
  ControllerFactory factory;
  ControllerParamTable params;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    const Entry* e = find(scenario.controller_kind);
    if (e != nullptr) {
      factory = e->factory;
      params = e->params;
    }
  }
  if (!factory) {
    std::string names;
    for (const std::string& k : kinds()) names += (names.empty() ? "" : ", ") + k;
    throw std::invalid_argument("controller.kind: no controller '" + scenario.controller_kind +
                                "' is registered; the kinds are: " + names);
  }
  // A factory sees only values its table accepts (an absent one is for its at() to report).
  if (const std::optional<ControllerParamIssue> issue =
          controller_params_issue(scenario.controller_kind, params, scenario.controller_params)) {
    throw std::invalid_argument(issue->key + ": " + issue->message);
  }
  return factory(scenario);
}

ControllerRegistry& controller_registry() {
  static ControllerRegistry registry;
  return registry;
}

void register_controller(std::string kind, std::string description, ControllerFactory factory) {
  controller_registry().add(std::move(kind), std::move(description), std::move(factory));
}

void register_controller(std::string kind, std::string description, ControllerParamTable params,
                         ControllerFactory factory) {
  controller_registry().add(std::move(kind), std::move(description), std::move(params),
                            std::move(factory));
}

}  // namespace quadforce
