#include "quadforce/tune/tune.hpp"

#include <fmt/format.h>
#include <nlopt.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>

#include "quadforce/io/input_limits.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/sweep/sweep.hpp"
#include "quadforce/tune/metric_value.hpp"

namespace quadforce::tune {
namespace {

using sweep::format_number;
using sweep::parse_number;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trimmed(std::string_view s) {
  const std::size_t first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const std::size_t last = s.find_last_not_of(" \t");
  return std::string(s.substr(first, last - first + 1));
}

/// The number at dotted `key` of the resolved scenario `root`, or why there is none.
std::optional<double> number_at(const YAML::Node& root, const std::string& key, std::string& why) {
  YAML::Node node = YAML::Clone(root);
  std::stringstream parts(key);
  std::string walked;
  for (std::string part; std::getline(parts, part, '.');) {
    if (!node.IsMap() || !node[part].IsDefined()) {
      why = walked.empty() ? fmt::format("{} is not a key of the scenario", key)
                           : fmt::format("{} is not a key of the scenario ({} has no key {})",
                                         key, walked, part);
      return std::nullopt;
    }
    walked += (walked.empty() ? "" : ".") + part;
    node.reset(node[part]);
  }
  if (node.IsNull()) {
    why = fmt::format("{} is null in the scenario (no value: for a limit, none); tune takes a "
                      "key that holds a number: give it one first, e.g. --set {}=NUMBER",
                      key, key);
    return std::nullopt;
  }
  if (node.IsSequence()) {
    why = fmt::format("{} is a list in the scenario ({} items); tune takes one number per key, "
                      "and the items of a list cannot be tuned one by one",
                      key, node.size());
    return std::nullopt;
  }
  if (node.IsMap()) {
    std::string keys;
    for (const auto& kv : node) keys += (keys.empty() ? "" : ", ") + kv.first.as<std::string>();
    why = fmt::format("{} is a section of keys in the scenario, not a number; tune one of its "
                      "keys: {}",
                      key, keys);
    return std::nullopt;
  }
  const std::optional<double> v = io::yaml_number(node.Scalar());
  if (!v) why = fmt::format("{} is not a number in the scenario (it is '{}')", key, node.Scalar());
  return v;
}

/// A sweep error about `--param X` re-worded for the --robust option it came from.
std::string as_robust(const std::string& message) {
  const std::string prefix = "--param ";
  if (message.rfind(prefix, 0) != 0) return message;
  return "--robust " + message.substr(prefix.size());
}

}  // namespace

double TuneParam::value(double u) const {
  const double c = std::clamp(u, 0.0, 1.0);
  const double x = log ? std::exp(std::log(lo) + c * (std::log(hi) - std::log(lo)))
                       : lo + c * (hi - lo);
  return std::clamp(x, lo, hi);  // exp and the sum may round a hair outside
}

double TuneParam::normalised(double x) const {
  const double c = std::clamp(x, lo, hi);
  const double u = log ? (std::log(c) - std::log(lo)) / (std::log(hi) - std::log(lo))
                       : (c - lo) / (hi - lo);
  return std::clamp(u, 0.0, 1.0);
}

TuneParam parse_tune_param(const std::string& argument) {
  const auto fail = [&](const std::string& why) {
    return TuneError(fmt::format("--param {}: {}", argument, why));
  };
  const std::size_t eq = argument.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw fail("expected KEY=LO:HI or KEY=LO:HI:log, e.g. force_control.filter.b=10:1000:log");
  }
  TuneParam p;
  p.key = argument.substr(0, eq);
  p.argument = argument;
  std::vector<std::string> fields;
  std::stringstream spec(argument.substr(eq + 1));
  for (std::string f; std::getline(spec, f, ':');) fields.push_back(f);
  if (!argument.empty() && argument.back() == ':') fields.emplace_back();
  if (fields.size() < 2 || fields.size() > 3) {
    throw fail("expected a range LO:HI or LO:HI:log (a tuned value is searched within it)");
  }
  if (fields.size() == 3) {
    if (fields[2] != "log") throw fail(fmt::format("expected 'log' after LO:HI, got '{}'", fields[2]));
    p.log = true;
  }
  const std::optional<double> lo = parse_number(fields[0]);
  const std::optional<double> hi = parse_number(fields[1]);
  if (!lo) throw fail(fmt::format("LO '{}' is not a finite number", fields[0]));
  if (!hi) throw fail(fmt::format("HI '{}' is not a finite number", fields[1]));
  if (!(*lo < *hi)) throw fail(fmt::format("expected LO < HI, got {} and {}", *lo, *hi));
  if (p.log && !(*lo > 0.0)) {
    throw fail(fmt::format("a log range needs 0 < LO, got LO = {}", *lo));
  }
  p.lo = *lo;
  p.hi = *hi;
  return p;
}

ConstraintText parse_constraint(const std::string& text) {
  const std::string option = fmt::format("--constraint \"{}\"", io::echoed_option(text));
  const std::size_t le = text.find("<=");
  const std::size_t ge = text.find(">=");
  const std::size_t at = std::min(le, ge);
  if (at == std::string::npos) {
    throw TuneError(fmt::format("{}: expected EXPR <= NUMBER or EXPR >= NUMBER", option));
  }
  if (text.find("<=", at + 2) != std::string::npos || text.find(">=", at + 2) != std::string::npos) {
    throw TuneError(fmt::format("{}: expected one <= or >= (EXPR <= NUMBER or EXPR >= NUMBER)",
                                option));
  }
  ConstraintText c;
  c.text = text;
  c.at_most = at == le;
  c.expression = trimmed(std::string_view(text).substr(0, at));
  const std::string rhs = trimmed(std::string_view(text).substr(at + 2));
  const std::optional<double> bound = parse_number(rhs);
  if (!bound) {
    throw TuneError(fmt::format("{}: the right side '{}' is not a number (write EXPR {} NUMBER)",
                                option, rhs, c.at_most ? "<=" : ">="));
  }
  if (c.expression.empty()) throw TuneError(fmt::format("{}: no expression before the operator", option));
  c.bound = *bound;
  return c;
}

const char* aggregate_name(Aggregate a) { return a == Aggregate::kWorst ? "worst" : "mean"; }

Aggregate parse_aggregate(const std::string& text) {
  if (text == "worst") return Aggregate::kWorst;
  if (text == "mean") return Aggregate::kMean;
  throw TuneError(fmt::format("--aggregate {}: expected worst or mean", text));
}

const char* algorithm_name(Algorithm a) {
  return a == Algorithm::kCobyla ? "LN_COBYLA" : "GN_ISRES";
}

Algorithm parse_algorithm(const std::string& text) {
  const std::string t = lower(text);
  if (t == "ln_cobyla" || t == "cobyla") return Algorithm::kCobyla;
  if (t == "gn_isres" || t == "isres") return Algorithm::kIsres;
  throw TuneError(fmt::format(
      "--algorithm {}: expected LN_COBYLA (local, the default) or GN_ISRES (global, seeded by "
      "--seed)",
      text));
}

Tuner::Tuner(TuneDefinition definition) : def_(std::move(definition)) {
  if (def_.params.empty()) {
    throw TuneError("tune needs at least one --param KEY=LO:HI[:log]");
  }
  if (def_.budget < 1) throw TuneError("--budget: expected at least 1 evaluation");
  if (def_.threads < 1) throw TuneError("--threads: expected at least 1");
  // Keys: each tuned once, none also in the robust set.
  for (std::size_t i = 0; i < def_.params.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (def_.params[i].key == def_.params[j].key) {
        throw TuneError(fmt::format("--param {}: {} is tuned already by --param {}",
                                    def_.params[i].argument, def_.params[i].key,
                                    def_.params[j].argument));
      }
    }
    for (const sweep::Param& r : def_.robust) {
      if (r.key == def_.params[i].key) {
        throw TuneError(fmt::format("--robust {}: {} is tuned by --param {}; a key is either tuned "
                                    "or varied over the robust set",
                                    r.argument(), r.key, def_.params[i].argument));
      }
    }
  }
  // Expressions, before any scenario is read.
  const std::span<const std::string_view> names = metric_names();
  expressions_.emplace_back(def_.objective,
                            fmt::format("--objective \"{}\"", io::echoed_option(def_.objective)),
                            names);
  for (const std::string& text : def_.constraints) {
    ConstraintText c = parse_constraint(text);
    expressions_.emplace_back(c.expression,
                              fmt::format("--constraint \"{}\"", io::echoed_option(text)), names);
    constraints_.push_back(std::move(c));
  }
  for (std::string_view n : names) {
    for (const Expression& e : expressions_) {
      if (std::find(e.used().begin(), e.used().end(), n) != e.used().end()) {
        used_.emplace_back(n);
        break;
      }
    }
  }

  // The scenario with --set, and where each tuned value starts.
  base_ = io::load_scenario(def_.base.source(), def_.base.overrides);
  const YAML::Node resolved = YAML::Load(io::scenario_to_yaml(base_));
  std::vector<double> x0;
  for (const TuneParam& p : def_.params) {
    std::string why;
    const std::optional<double> v = number_at(resolved, p.key, why);
    if (!v) throw TuneError(fmt::format("--param {}: {}", p.argument, why));
    StartValue s;
    s.scenario_value = *v;
    s.start = std::clamp(*v, p.lo, p.hi);
    s.clamped = s.start != *v;
    start_.push_back(s);
    x0.push_back(s.start);
  }
  // The scenario must accept both ends of every range (the others at their start).
  for (std::size_t i = 0; i < def_.params.size(); ++i) {
    for (const double end : {def_.params[i].lo, def_.params[i].hi}) {
      std::vector<double> x = x0;
      x[i] = end;
      try {
        (void)io::load_scenario(def_.base.source(), overrides(x));
      } catch (const io::ScenarioError& e) {
        throw TuneError(fmt::format("--param {}: the scenario rejects {} = {}: {}",
                                    def_.params[i].argument, def_.params[i].key,
                                    format_number(end), e.what()));
      }
    }
  }
  // The robust set, checked as a sweep: its keys, sizes and draws.
  try {
    runs_per_evaluation_ = robust_plan(x0).run_count();
  } catch (const sweep::SweepError& e) {
    throw TuneError(as_robust(e.what()));
  }
  // Before the first evaluation, every run of the robust set is checked as `run` would check it
  // (kinds/scenario_check.hpp), at the start and at both ends of every range (the others at their
  // start): a value the scenario refuses there is an error, not a penalised evaluation.
  // Without --robust the ends are loaded above; the start (clamped into the ranges) here.
  {
    std::vector<std::pair<std::string, std::vector<double>>> points{{"the start", x0}};
    for (std::size_t i = 0; i < def_.params.size() && !def_.robust.empty(); ++i) {
      for (const double end : {def_.params[i].lo, def_.params[i].hi}) {
        std::vector<double> x = x0;
        x[i] = end;
        points.emplace_back(fmt::format("{} = {}", def_.params[i].key, format_number(end)), x);
      }
    }
    for (const auto& [where, x] : points) {
      const sweep::SweepPlan plan = robust_plan(x);
      if (const std::optional<std::string> refused =
              sweep::refused_runs(plan, plan.runs(), def_.threads)) {
        throw TuneError(def_.robust.empty()
                            ? fmt::format("the scenario refuses the start of the search: {}",
                                          *refused)
                            : fmt::format("--robust: the scenario refuses a run of the robust set "
                                          "at {}: {}",
                                          where, *refused));
      }
    }
  }
}

Tuner::~Tuner() = default;

std::vector<std::string> Tuner::overrides(const std::vector<double>& x) const {
  std::vector<std::string> o = def_.base.overrides;
  for (std::size_t i = 0; i < def_.params.size(); ++i) {
    o.push_back(def_.params[i].key + "=" + format_number(x[i]));
  }
  return o;
}

sweep::SweepPlan Tuner::robust_plan(const std::vector<double>& x) const {
  // Without --robust, a sweep of one run: the first tuned key at its own value.
  sweep::SweepDefinition d;
  d.base = sweep::BaseScenario{def_.base.origin, def_.base.default_name, def_.base.text,
                               overrides(x)};
  d.params = def_.robust;
  if (d.params.empty()) d.params.push_back(sweep::parse_param(def_.params[0].key, format_number(x[0])));
  d.samples = def_.samples;
  d.seed = def_.seed;
  return sweep::SweepPlan(std::move(d));
}

Evaluation Tuner::evaluate(const std::vector<double>& x) const {
  Evaluation ev;
  ev.values = x;
  const std::size_t m = constraints_.size();

  // The robust set as a sweep of the scenario with these values.
  const sweep::SweepPlan plan = robust_plan(x);
  sweep::ExecuteOptions options;
  options.threads = def_.threads;
  const sweep::SweepResults results = sweep::execute(plan, options);

  const auto describe = [&](const sweep::RunOutcome& o) {
    if (def_.robust.empty()) return std::string("the run");
    std::string values;
    const std::vector<std::string> v = plan.values(o.run);
    for (std::size_t j = 0; j < v.size(); ++j) {
      values += fmt::format("{}{}={}", j == 0 ? "" : ", ", plan.definition().params[j].key, v[j]);
    }
    return fmt::format("run {} ({})", o.run, values);
  };

  std::vector<double> objective;
  std::vector<std::vector<double>> g(m);
  for (const sweep::RunOutcome& o : results.outcomes) {
    // The metrics that the expressions use, by name.
    std::vector<std::optional<double>> metric(used_.size());
    std::string missing;
    if (o.status != sweep::RunStatus::kOk) {
      missing = fmt::format("{} {}: {}", describe(o), sweep::status_name(o.status), o.message);
    } else {
      for (std::size_t k = 0; k < used_.size(); ++k) {
        metric[k] = metric_value(o, used_[k]);
        if (!metric[k] && missing.empty()) {
          missing = fmt::format("{}: {} is null", describe(o), used_[k]);
        }
      }
    }
    if (!missing.empty()) {
      ++ev.failed_runs;
      if (ev.note.empty()) ev.note = missing;
      continue;
    }
    const auto value_of = [&](const Expression& e) {
      std::vector<double> values;
      for (const std::string& name : e.used()) {
        const auto k = static_cast<std::size_t>(
            std::find(used_.begin(), used_.end(), name) - used_.begin());
        values.push_back(*metric[k]);
      }
      return e.evaluate(values);
    };
    const double f = value_of(expressions_[0]);
    std::vector<double> gi(m);
    bool finite = std::isfinite(f);
    for (std::size_t j = 0; j < m; ++j) {
      const double lhs = value_of(expressions_[j + 1]);
      gi[j] = constraints_[j].at_most ? lhs - constraints_[j].bound : constraints_[j].bound - lhs;
      finite = finite && std::isfinite(gi[j]);
    }
    if (!finite) {
      ++ev.failed_runs;
      if (ev.note.empty()) ev.note = fmt::format("{}: an expression is not finite", describe(o));
      continue;
    }
    objective.push_back(f);
    for (std::size_t j = 0; j < m; ++j) g[j].push_back(gi[j]);
  }

  ev.penalised = ev.failed_runs > 0;
  if (ev.penalised) {
    ev.objective = kPenalty;
    ev.g.assign(m, kPenalty);
    return ev;
  }
  const auto aggregate = [&](const std::vector<double>& v) {
    if (def_.aggregate == Aggregate::kWorst) return *std::max_element(v.begin(), v.end());
    double sum = 0.0;
    for (double e : v) sum += e;
    return sum / static_cast<double>(v.size());
  };
  ev.objective = aggregate(objective);
  ev.feasible = true;
  for (std::size_t j = 0; j < m; ++j) {
    ev.g.push_back(aggregate(g[j]));
    ev.feasible = ev.feasible && ev.g.back() <= 0.0;
  }
  return ev;
}

namespace {

/// What the NLopt callbacks share: the evaluations so far, the last one's point (a constraint
/// call for the same point reuses it) and an error to rethrow after optimize().
struct Search {
  const Tuner* tuner = nullptr;
  TuneResult* result = nullptr;
  const std::function<void(const Evaluation&)>* progress = nullptr;
  std::vector<double> last_u;
  std::exception_ptr error;

  const Evaluation& at(const double* u, unsigned n) {
    const std::vector<double> point(u, u + n);
    if (!result->evaluations.empty() && point == last_u) return result->evaluations.back();
    const std::vector<TuneParam>& params = tuner->definition().params;
    std::vector<double> x(n);
    for (unsigned i = 0; i < n; ++i) x[i] = params[i].value(point[i]);
    Evaluation ev = tuner->evaluate(x);
    ev.index = result->evaluations.size();
    std::optional<double> best =
        result->evaluations.empty() ? std::nullopt : result->evaluations.back().best_objective;
    if (ev.feasible && (!best || ev.objective < *best)) best = ev.objective;
    ev.best_objective = best;
    result->evaluations.push_back(std::move(ev));
    last_u = point;
    if (*progress) (*progress)(result->evaluations.back());
    return result->evaluations.back();
  }
};

double objective_callback(unsigned n, const double* u, double* /*grad*/, void* data) {
  auto* s = static_cast<Search*>(data);
  try {
    return s->at(u, n).objective;
  } catch (...) {
    s->error = std::current_exception();
    throw nlopt::forced_stop();
  }
}

void constraints_callback(unsigned m, double* g, unsigned n, const double* u, double* /*grad*/,
                          void* data) {
  auto* s = static_cast<Search*>(data);
  try {
    const Evaluation& ev = s->at(u, n);
    for (unsigned j = 0; j < m; ++j) g[j] = ev.g[j];
  } catch (...) {
    s->error = std::current_exception();
    throw nlopt::forced_stop();
  }
}

const char* result_name(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "SUCCESS";
    case nlopt::STOPVAL_REACHED: return "STOPVAL_REACHED";
    case nlopt::FTOL_REACHED: return "FTOL_REACHED";
    case nlopt::XTOL_REACHED: return "XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED: return "MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED: return "MAXTIME_REACHED";
    case nlopt::ROUNDOFF_LIMITED: return "ROUNDOFF_LIMITED";
    case nlopt::FORCED_STOP: return "FORCED_STOP";
    default: return "FAILURE";
  }
}

/// The largest g of an evaluation (0 without constraints).
double largest_g(const Evaluation& e) {
  return e.g.empty() ? 0.0 : *std::max_element(e.g.begin(), e.g.end());
}

}  // namespace

TuneResult Tuner::run(const std::function<void(const Evaluation&)>& progress) const {
  TuneResult result;
  result.start = start_;
  const auto n = static_cast<unsigned>(def_.params.size());
  const nlopt::algorithm algorithm =
      def_.algorithm == Algorithm::kCobyla ? nlopt::LN_COBYLA : nlopt::GN_ISRES;
  nlopt::opt opt(algorithm, n);
  // NLopt's one generator, for GN_ISRES (COBYLA draws nothing): the same seed, the same search.
  nlopt::srand(static_cast<unsigned long>(def_.seed));
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  Search search;
  search.tuner = this;
  search.result = &result;
  search.progress = &progress;
  opt.set_min_objective(objective_callback, &search);
  if (!constraints_.empty()) {
    opt.add_inequality_mconstraint(constraints_callback, &search,
                                   std::vector<double>(constraints_.size(), 0.0));
  }
  opt.set_maxeval(static_cast<int>(std::min<std::uint64_t>(def_.budget, 1'000'000'000)));
  // Normalised space: a quarter of each range first; stop once steps are 1e-4 of it.
  opt.set_initial_step(std::vector<double>(n, 0.25));
  opt.set_xtol_abs(std::vector<double>(n, 1e-4));

  std::vector<double> u(n);
  for (unsigned i = 0; i < n; ++i) u[i] = def_.params[i].normalised(start_[i].start);
  double f = 0.0;
  try {
    result.stop_reason = result_name(opt.optimize(u, f));
  } catch (const nlopt::forced_stop&) {
    if (search.error) std::rethrow_exception(search.error);
    result.stop_reason = "FORCED_STOP";
  } catch (const nlopt::roundoff_limited&) {
    result.stop_reason = "ROUNDOFF_LIMITED";
  }
  if (search.error) std::rethrow_exception(search.error);
  if (result.evaluations.empty()) throw TuneError("the optimiser stopped before any evaluation");

  // The best: feasible and lowest; else the least violation among the unpenalised.
  std::optional<std::size_t> best;
  for (const Evaluation& e : result.evaluations) {
    if (e.feasible && (!best || e.objective < result.evaluations[*best].objective)) best = e.index;
  }
  result.best_feasible = best.has_value();
  if (!best) {
    for (const Evaluation& e : result.evaluations) {
      if (e.penalised) continue;
      const Evaluation* b = best ? &result.evaluations[*best] : nullptr;
      if (!b || largest_g(e) < largest_g(*b) ||
          (largest_g(e) == largest_g(*b) && e.objective < b->objective)) {
        best = e.index;
      }
    }
  }
  result.best = best.value_or(0);
  result.best_scenario =
      io::load_scenario(def_.base.source(), overrides(result.evaluations[result.best].values));
  return result;
}

std::string evaluations_csv(const TuneDefinition& d, const TuneResult& r) {
  std::string csv = "evaluation";
  // (Appended a piece at a time: `"," + text` trips GCC 12's false -Wrestrict.)
  for (const TuneParam& p : d.params) {
    csv += ',';
    csv += sweep::csv_field(p.key);
  }
  csv += ",objective";
  for (std::size_t j = 0; j < d.constraints.size(); ++j) csv += fmt::format(",g{}", j + 1);
  csv += ",failed_runs,feasible,best_objective,note\n";
  for (const Evaluation& e : r.evaluations) {
    csv += fmt::format("{}", e.index);
    for (double v : e.values) {
      csv += ',';
      csv += format_number(v);
    }
    csv += ',';
    csv += format_number(e.objective);
    for (double g : e.g) {
      csv += ',';
      csv += format_number(g);
    }
    csv += fmt::format(",{},{},{},{}\n", e.failed_runs, e.feasible ? "true" : "false",
                       e.best_objective ? format_number(*e.best_objective) : std::string(),
                       sweep::csv_field(e.note, true));
  }
  return csv;
}

nlohmann::ordered_json tune_json(const Tuner& tuner, const TuneResult& r,
                                 const std::vector<std::string>& command, double wall_time_s) {
  const TuneDefinition& d = tuner.definition();
  nlohmann::ordered_json j;
  j["command"] = command;
  j["scenario"] = tuner.base_scenario().name;
  j["scenario_origin"] = d.base.origin;
  j["overrides"] = d.base.overrides;
  j["algorithm"] = algorithm_name(d.algorithm);
  j["aggregate"] = aggregate_name(d.aggregate);
  j["budget"] = d.budget;
  j["seed"] = d.seed;
  nlohmann::ordered_json params = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < d.params.size(); ++i) {
    const TuneParam& p = d.params[i];
    nlohmann::ordered_json e;
    e["key"] = p.key;
    e["lo"] = p.lo;
    e["hi"] = p.hi;
    e["scale"] = p.log ? "log" : "linear";
    e["scenario_value"] = r.start[i].scenario_value;
    e["start"] = r.start[i].start;
    e["start_clamped"] = r.start[i].clamped;
    params.push_back(e);
  }
  j["params"] = params;
  nlohmann::ordered_json robust = nlohmann::ordered_json::array();
  for (const sweep::Param& p : d.robust) robust.push_back(p.argument());
  j["robust"] = robust;
  j["samples"] = d.samples;
  j["runs_per_evaluation"] = tuner.runs_per_evaluation();
  j["objective"] = d.objective;
  nlohmann::ordered_json constraints = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < d.constraints.size(); ++k) {
    const ConstraintText c = parse_constraint(d.constraints[k]);
    nlohmann::ordered_json e;
    e["column"] = fmt::format("g{}", k + 1);
    e["constraint"] = c.text;
    e["g"] = c.at_most ? fmt::format("({}) - {}", c.expression, format_number(c.bound))
                       : fmt::format("{} - ({})", format_number(c.bound), c.expression);
    constraints.push_back(e);
  }
  j["constraints"] = constraints;
  j["penalty"] = kPenalty;
  j["evaluations"] = r.evaluations.size();
  j["feasible_evaluations"] = std::count_if(r.evaluations.begin(), r.evaluations.end(),
                                            [](const Evaluation& e) { return e.feasible; });
  j["stop_reason"] = r.stop_reason;
  const Evaluation& b = r.evaluations[r.best];
  nlohmann::ordered_json best;
  best["evaluation"] = b.index;
  best["feasible"] = r.best_feasible;
  nlohmann::ordered_json values;
  for (std::size_t i = 0; i < d.params.size(); ++i) values[d.params[i].key] = b.values[i];
  best["values"] = values;
  best["objective"] = b.objective;
  best["g"] = b.g;
  best["failed_runs"] = b.failed_runs;
  j["best"] = best;
  j["wall_time_s"] = wall_time_s;
  return j;
}

}  // namespace quadforce::tune
