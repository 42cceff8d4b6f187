#include "quadforce/kinds/controller_registry.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>


namespace quadforce {

ControllerRegistry::ControllerRegistry() { register_builtin_kinds(*this); }

const ControllerKind* ControllerRegistry::find(std::string_view kind) const {
  for (const ControllerKind& e : entries_) {
    if (e.name == kind) return &e;
  }
  return nullptr;
}

void ControllerRegistry::add(std::string kind, std::string description,
                             ControllerFactory factory) {
  add(std::move(kind), std::move(description), ControllerParamTable{}, std::move(factory));
}

void ControllerRegistry::add(std::string kind, std::string description,
                             ControllerParamTable params, ControllerFactory factory) {
  ControllerKind k;
  k.name = std::move(kind);
  k.description = std::move(description);
  k.factory = std::move(factory);
  k.params = std::move(params);
  add(std::move(k));
}

void ControllerRegistry::add(ControllerKind k) {
  const std::string& kind = k.name;
  const bool plain = !kind.empty() && kind.find_first_not_of(
                                          "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                          "0123456789_-") == std::string::npos;
  if (!plain) {
    throw std::invalid_argument("ControllerRegistry::add: a kind is letters, digits, '_' or "
                                "'-', got '" + kind + "'");
  }
  if (!k.factory) throw std::invalid_argument("ControllerRegistry::add: no factory for '" + kind + "'");
  if (const std::string issue = controller_param_table_issue(kind, k.params); !issue.empty()) {
    throw std::invalid_argument("ControllerRegistry::add: " + issue);
  }
  if (k.law && k.law->kind() != kind) {
    throw std::invalid_argument("ControllerRegistry::add: the compiled law of '" + kind +
                                "' is the law of '" + k.law->kind() + "'");
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  if (find(kind) != nullptr) {
    throw std::invalid_argument("ControllerRegistry::add: controller kind '" + kind +
                                "' is already registered");
  }
  entries_.push_back(std::move(k));
}

bool ControllerRegistry::contains(std::string_view kind) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return find(kind) != nullptr;
}

std::vector<std::string> ControllerRegistry::kinds() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> names;
  for (const ControllerKind& e : entries_) names.push_back(e.name);
  std::sort(names.begin(), names.end());
  return names;
}

std::string ControllerRegistry::description(std::string_view kind) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const ControllerKind* e = find(kind);
  return e != nullptr ? e->description : std::string();
}

ControllerParamTable ControllerRegistry::params(std::string_view kind) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const ControllerKind* e = find(kind);
  return e != nullptr ? e->params : ControllerParamTable{};
}

const CompiledLaw* ControllerRegistry::compiled_law(std::string_view kind) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const ControllerKind* e = find(kind);
  return e != nullptr ? e->law.get() : nullptr;
}

ContactLinearisation ControllerRegistry::linearisation(std::string_view kind) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const ControllerKind* e = find(kind);
  return e != nullptr ? e->linearisation : nullptr;
}

bool ControllerRegistry::has_check(std::string_view kind) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const ControllerKind* e = find(kind);
  return e != nullptr && static_cast<bool>(e->check);
}

std::optional<ScenarioIssue> ControllerRegistry::check(const Scenario& scenario) const {
  ControllerCheck check;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (const ControllerKind* e = find(scenario.controller_kind)) check = e->check;
  }
  return check ? check(scenario) : std::nullopt;
}

BatchRunResult ControllerRegistry::simulate(const Simulator& simulation, Controller& controller,
                                            SampleSink* sink) const {
  if (const CompiledLaw* law = compiled_law(simulation.scenario().controller_kind)) {
    return law->simulate(simulation, sink);
  }
  return simulation.simulate(controller, sink);
}

bool ControllerRegistry::share_lanes(const Simulator& a, const Simulator& b) const {
  const CompiledLaw* law = compiled_law(a.scenario().controller_kind);
  return law != nullptr && a.batches_with(b) && law->same_branches(a.scenario(), b.scenario());
}

std::unique_ptr<Controller> ControllerRegistry::make(const Scenario& scenario) const {
  ControllerFactory factory;
  ControllerParamTable params;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    const ControllerKind* e = find(scenario.controller_kind);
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
