// `quadforce tune`: derivative-free optimisation of scenario values (NLopt) against an
// objective and constraints written over a run's metrics, each evaluation a small sweep over a
// robust set. The method, its penalty and its outputs are documented in docs/tuning.md. NLopt
// and muParser stay out of this header.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "quadforce/sim/scenario.hpp"
#include "quadforce/sweep/param_spec.hpp"
#include "quadforce/sweep/sweep.hpp"
#include "quadforce/tune/expression.hpp"

namespace quadforce::tune {

/// `--param KEY=LO:HI[:log]`: a tuned scenario value and its range (log: searched on log x,
/// 0 < LO).
struct TuneParam {
  std::string key;
  double lo = 0.0;
  double hi = 0.0;
  bool log = false;
  std::string argument;  ///< "KEY=LO:HI[:log]" as given, for messages

  /// x in [lo, hi] from u in [0, 1] (clamped into both), and back.
  double value(double u) const;
  double normalised(double x) const;
};

/// Parses "KEY=LO:HI[:log]" (throws TuneError naming "--param ARGUMENT").
TuneParam parse_tune_param(const std::string& argument);

/// `--constraint "EXPR <= NUMBER"` or `"EXPR >= NUMBER"`: g = EXPR - NUMBER or NUMBER - EXPR,
/// feasible when g <= 0 (NLopt's form).
struct ConstraintText {
  std::string text;  ///< as given
  std::string expression;
  bool at_most = true;  ///< <= (else >=)
  double bound = 0.0;
};

/// Splits a --constraint at its one <= or >= (throws TuneError naming the option).
ConstraintText parse_constraint(const std::string& text);

enum class Aggregate { kWorst, kMean };
const char* aggregate_name(Aggregate a);
/// "worst" or "mean" (throws TuneError naming --aggregate).
Aggregate parse_aggregate(const std::string& text);

enum class Algorithm { kCobyla, kIsres };
/// NLopt's name: "LN_COBYLA" or "GN_ISRES".
const char* algorithm_name(Algorithm a);
/// LN_COBYLA or GN_ISRES, in any case, or cobyla / isres (throws TuneError naming
/// --algorithm).
Algorithm parse_algorithm(const std::string& text);

/// The objective (and every g) of an evaluation that could not be scored: a run of its set did
/// not finish ok, a metric that an expression uses was null, or an expression was not finite.
/// Large and finite, so that the optimiser keeps going and moves away.
inline constexpr double kPenalty = 1e6;

struct TuneDefinition {
  sweep::BaseScenario base;  ///< the scenario and its --set overrides
  std::vector<TuneParam> params;
  std::string objective;
  std::vector<std::string> constraints;
  std::vector<sweep::Param> robust;  ///< the sweep params of the robust set
  std::uint64_t samples = 1;         ///< draws per grid point of the robust set (random params)
  Aggregate aggregate = Aggregate::kWorst;
  Algorithm algorithm = Algorithm::kCobyla;
  std::uint64_t budget = 100;  ///< the most evaluations
  std::uint64_t seed = 0;      ///< of the robust set's draws and of GN_ISRES
  unsigned threads = 1;
};

/// Where a tuned value starts: the scenario's, clamped into the range.
struct StartValue {
  double scenario_value = 0.0;
  double start = 0.0;
  bool clamped = false;
};

/// One evaluation: the values tried and what the robust set gave.
struct Evaluation {
  std::size_t index = 0;       ///< from 0, in the order of the optimiser's calls
  std::vector<double> values;  ///< one per param
  double objective = 0.0;      ///< aggregated; kPenalty when penalised
  std::vector<double> g;       ///< one per constraint, aggregated; kPenalty when penalised
  std::size_t failed_runs = 0;  ///< runs of the set not ok, or with a used metric null
  bool penalised = false;      ///< failed_runs > 0, or an expression not finite
  bool feasible = false;       ///< not penalised and every g <= 0
  std::optional<double> best_objective;  ///< the best feasible objective so far, this included
  std::string note;  ///< why it is penalised (the first failing run), else empty
};

struct TuneResult {
  std::vector<StartValue> start;  ///< one per param
  std::vector<Evaluation> evaluations;
  /// The best feasible evaluation (lowest objective, the first of equals); without one, the
  /// unpenalised evaluation with the smallest largest g (then the lowest objective); without
  /// that, evaluation 0.
  std::size_t best = 0;
  bool best_feasible = false;
  std::string stop_reason;  ///< NLopt's result, e.g. MAXEVAL_REACHED, XTOL_REACHED
  Scenario best_scenario;   ///< the base scenario with the best values (the robust keys at base)
};

/// A checked tuning problem. The constructor checks every option, the keys, the ranges (the
/// scenario must load at both ends of each) and the robust set before any run: it throws
/// TuneError naming the option, or io::ScenarioError for the scenario itself.
class Tuner {
 public:
  explicit Tuner(TuneDefinition definition);
  ~Tuner();
  Tuner(const Tuner&) = delete;
  Tuner& operator=(const Tuner&) = delete;

  const TuneDefinition& definition() const { return def_; }
  const Scenario& base_scenario() const { return base_; }
  const std::vector<StartValue>& start() const { return start_; }
  /// Runs in each evaluation (the robust grid times its samples; 1 without --robust).
  std::size_t runs_per_evaluation() const { return runs_per_evaluation_; }

  /// Evaluates the values `x` (one per param), as the optimiser does.
  Evaluation evaluate(const std::vector<double>& x) const;

  /// Runs the optimiser to its budget or convergence; `progress` is called after every
  /// evaluation.
  TuneResult run(const std::function<void(const Evaluation&)>& progress = {}) const;

 private:
  std::vector<std::string> overrides(const std::vector<double>& x) const;
  /// The robust set at x as a sweep (throws sweep::SweepError, io::ScenarioError).
  sweep::SweepPlan robust_plan(const std::vector<double>& x) const;

  TuneDefinition def_;
  Scenario base_;
  std::vector<StartValue> start_;
  std::vector<Expression> expressions_;  ///< the objective, then the constraints' left sides
  std::vector<ConstraintText> constraints_;
  std::vector<std::string> used_;  ///< the metrics any expression uses, each once
  std::size_t runs_per_evaluation_ = 1;
};

/// evaluations.csv: evaluation, each param, objective, g1..gm, failed_runs, feasible,
/// best_objective (empty until a feasible one), note.
std::string evaluations_csv(const TuneDefinition& definition, const TuneResult& result);
/// tune.json's content; `wall_time_s` is its only field that changes from run to run.
nlohmann::ordered_json tune_json(const Tuner& tuner, const TuneResult& result,
                                 const std::vector<std::string>& command, double wall_time_s);

}  // namespace quadforce::tune
