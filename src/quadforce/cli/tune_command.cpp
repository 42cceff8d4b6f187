#include "quadforce/cli/tune_command.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>

#include "quadforce/cli/plot_command.hpp"
#include "quadforce/cli/plot_script.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/files.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/sweep/param_spec.hpp"
#include "quadforce/sweep/sweep.hpp"
#include "quadforce/tune/tune.hpp"

namespace quadforce::cli {
namespace {

using Clock = std::chrono::steady_clock;

/// The command as tune.json records it: every option spelled out, defaults included, so that
/// the same search gives the same file however it was typed.
std::vector<std::string> command_of(const TuneOptions& o, const tune::TuneDefinition& d) {
  std::vector<std::string> c{"quadforce", "tune", o.source};
  for (const tune::TuneParam& p : d.params) c.insert(c.end(), {"--param", p.argument});
  c.insert(c.end(), {"--objective", d.objective});
  for (const std::string& s : d.constraints) c.insert(c.end(), {"--constraint", s});
  for (const sweep::Param& p : d.robust) c.insert(c.end(), {"--robust", p.argument()});
  if (!d.robust.empty()) c.insert(c.end(), {"--samples", fmt::format("{}", d.samples)});
  c.insert(c.end(), {"--aggregate", tune::aggregate_name(d.aggregate), "--budget",
                     fmt::format("{}", d.budget), "--seed", fmt::format("{}", d.seed),
                     "--algorithm", tune::algorithm_name(d.algorithm)});
  for (const std::string& s : d.base.overrides) c.insert(c.end(), {"--set", s});
  c.insert(c.end(), {"--out", o.out});
  return c;
}

std::string numbers(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + fmt::format("{:.6g}", x);
  return "[" + s + "]";
}

}  // namespace

CLI::App* add_tune_command(CLI::App& app, TuneOptions& o) {
  CLI::App* sub = app.add_subcommand(
      "tune",
      "Optimise scenario values (NLopt) for an objective under constraints over the metrics, "
      "each evaluation over a robust set; write best.yaml, evaluations.csv, tune.json and "
      "convergence.png/.svg");
  sub->add_option("scenario", o.source, "Built-in scenario name or YAML scenario file")
      ->required();
  // One value per option, repeatable, so that a positional after it stays positional.
  const auto repeated = [&](const char* name, std::vector<std::string>& into, const char* type,
                            const char* help) {
    return sub->add_option(name, into, help)
        ->type_name(type)
        ->expected(1)
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  };
  repeated("--param", o.params, "KEY=LO:HI[:log]",
           "A tuned value and its range (log: searched on a log scale); repeatable")
      ->required();
  sub->add_option("--objective", o.objective,
                  "Expression over the metrics to minimise, e.g. "
                  "\"force_rms_error_N + 0.1*impact_peak_force_N\"")
      ->type_name("EXPR")
      ->required();
  repeated("--constraint", o.constraints, "\"EXPR <= N\"",
           "A constraint EXPR <= NUMBER or EXPR >= NUMBER over the metrics; repeatable");
  repeated("--robust", o.robust, "KEY=SPEC",
           "A key varied over the robust set, SPEC as `sweep --param` (list, "
           "start:stop:count[:log], uniform:lo:hi, loguniform:lo:hi, normal:mean:sd); every "
           "evaluation runs the whole set");
  sub->add_option("--samples", o.samples,
                  "Draws per grid point of the robust set's random params (default 1)")
      ->type_name("M");
  sub->add_option("--aggregate", o.aggregate,
                  "Over the robust set: worst (max of the objective and of each g, the default) "
                  "or mean")
      ->type_name("worst|mean");
  sub->add_option("--budget", o.budget, "Most evaluations (default 100)")->type_name("N");
  sub->add_option("--seed", o.seed, "Seed of the robust set's draws and of GN_ISRES (default 0)")
      ->type_name("S");
  sub->add_option("--threads", o.threads,
                  "Worker threads for the runs of an evaluation (default: the CPUs this process "
                  "may use)")
      ->type_name("N");
  sub->add_option("--algorithm", o.algorithm,
                  "LN_COBYLA (local, derivative-free, the default) or GN_ISRES (global, "
                  "stochastic)")
      ->type_name("NAME");
  repeated("--set", o.sets, "KEY=VALUE", "Override a value of the scenario for every run");
  sub->add_option("--out", o.out, "Output directory")->type_name("DIR")->required();
  sub->footer(
      "Example:\n"
      "  quadforce tune examples/tune/user-drone.yaml --param force_control.filter.b=1:1000:log\n"
      "    --objective force_settling_after_contact_s --constraint \"impact_peak_force_N <= 12\"\n"
      "    --robust environment.surface.stiffness=200,300,450 --budget 60 --out runs/tune\n"
      "Metrics, penalty and files: docs/tuning.md.");
  return sub;
}

int run_tune_command(const TuneOptions& o) {
  tune::TuneDefinition d;
  // Every option is checked before the scenario is read, and everything before a run.
  for (const std::string& p : o.params) d.params.push_back(tune::parse_tune_param(p));
  for (const std::string& r : o.robust) {
    try {
      d.robust.push_back(sweep::parse_param(r));
    } catch (const sweep::SweepError& e) {
      const std::string why = e.what();
      throw tune::TuneError(why.rfind("--param ", 0) == 0 ? "--robust " + why.substr(8) : why);
    }
  }
  const auto count = [](const std::string& text, std::uint64_t min, std::uint64_t max,
                        const char* option) {
    try {
      return sweep::parse_count(text, min, max, fmt::format("{} {}", option, text));
    } catch (const sweep::SweepError& e) {
      throw tune::TuneError(e.what());
    }
  };
  d.samples = count(o.samples, 1, sweep::kMaxRuns, "--samples");
  if (d.samples != 1 && !std::any_of(d.robust.begin(), d.robust.end(),
                                     [](const sweep::Param& p) { return p.is_random(); })) {
    throw tune::TuneError(fmt::format(
        "--samples {}: only with a random --robust param (uniform:lo:hi, loguniform:lo:hi or "
        "normal:mean:sd)",
        o.samples));
  }
  d.budget = count(o.budget, 1, 1'000'000, "--budget");
  d.seed = count(o.seed, 0, UINT64_MAX, "--seed");
  d.threads = o.threads.empty() ? sweep::default_threads()
                                : static_cast<unsigned>(count(o.threads, 1, 4096, "--threads"));
  d.aggregate = tune::parse_aggregate(o.aggregate);
  d.algorithm = tune::parse_algorithm(o.algorithm);
  d.objective = o.objective;
  d.constraints = o.constraints;
  d.base = sweep::BaseScenario::from(io::resolve_scenario_source(o.source), o.sets);
  const std::vector<std::string> command = command_of(o, d);
  const tune::Tuner tuner(std::move(d));
  const tune::TuneDefinition& def = tuner.definition();

  // Claimed before the first run: a bad or busy --out fails now; a Ctrl-C leaves nothing.
  io::OutputDir out(o.out, io::OutputDir::OnSignal::kRemove);
  fmt::print("tune {}: {} over {} param{}, {} run{} per evaluation ({} over the robust set), "
             "budget {} evaluations, {} thread{}\n",
             tuner.base_scenario().name, tune::algorithm_name(def.algorithm), def.params.size(),
             def.params.size() == 1 ? "" : "s", tuner.runs_per_evaluation(),
             tuner.runs_per_evaluation() == 1 ? "" : "s", tune::aggregate_name(def.aggregate),
             def.budget, def.threads, def.threads == 1 ? "" : "s");
  for (std::size_t i = 0; i < def.params.size(); ++i) {
    const tune::StartValue& s = tuner.start()[i];
    if (s.clamped) {
      fmt::print("  start {} = {} (the scenario's {} clamped into [{}, {}])\n", def.params[i].key,
                 sweep::format_number(s.start), sweep::format_number(s.scenario_value),
                 sweep::format_number(def.params[i].lo), sweep::format_number(def.params[i].hi));
    } else {
      fmt::print("  start {} = {} (the scenario's value)\n", def.params[i].key,
                 sweep::format_number(s.start));
    }
  }
  std::fflush(stdout);

  const auto start_time = Clock::now();
  const tune::TuneResult result = tuner.run([&](const tune::Evaluation& e) {
    std::string line = fmt::format("tune: evaluation {}/{}: {} objective {:.6g}", e.index + 1,
                                   def.budget, numbers(e.values), e.objective);
    if (!e.g.empty()) line += " g " + numbers(e.g);
    line += e.penalised ? fmt::format(" penalised ({})", e.note)
                        : (e.feasible ? " feasible" : " infeasible");
    if (e.best_objective) line += fmt::format("; best {:.6g}", *e.best_objective);
    std::fputs((line + "\n").c_str(), stderr);
  });
  const double wall = std::chrono::duration<double>(Clock::now() - start_time).count();

  const std::string best_yaml = io::scenario_to_yaml(result.best_scenario);
  const std::string csv = tune::evaluations_csv(def, result);
  const std::string json = tune::tune_json(tuner, result, command, wall).dump(2) + "\n";
  out.stage("best.yaml", best_yaml);
  out.stage("evaluations.csv", csv);
  out.stage("tune.json", json);
  // The figure from the staged CSV, into the staging directory; published with the rest.
  const int status = run_python_script(
      tune_plot_script(),
      {"--csv=" + out.staging_path() + "/evaluations.csv", "--stage=" + out.staging_path(),
       "--title=" + fmt::format("quadforce tune {}: {} ({} aggregate)",
                                tuner.base_scenario().name, tune::algorithm_name(def.algorithm),
                                tune::aggregate_name(def.aggregate))},
      nullptr);
  if (status != 0) {
    throw PlotError(fmt::format("the convergence plot failed (exit status {}); nothing was "
                                "written to {}",
                                status, o.out));
  }
  const std::vector<std::string> written = out.commit_staged();

  const tune::Evaluation& b = result.evaluations[result.best];
  fmt::print("{} evaluations in {:.2f} s (stopped: {}), {} feasible\n", result.evaluations.size(),
             wall, result.stop_reason,
             std::count_if(result.evaluations.begin(), result.evaluations.end(),
                           [](const tune::Evaluation& e) { return e.feasible; }));
  if (result.best_feasible) {
    fmt::print("best: evaluation {}: objective {}\n", b.index, sweep::format_number(b.objective));
  } else {
    fmt::print("no feasible evaluation: best.yaml is evaluation {}, the least violation{}\n",
               b.index, b.penalised ? " (every evaluation was penalised)" : "");
  }
  for (std::size_t i = 0; i < def.params.size(); ++i) {
    fmt::print("  {} = {}\n", def.params[i].key, sweep::format_number(b.values[i]));
  }
  for (std::size_t j = 0; j < b.g.size(); ++j) {
    fmt::print("  g{} = {}  ({})\n", j + 1, sweep::format_number(b.g[j]), def.constraints[j]);
  }
  std::string names;
  for (const std::string& n : written) names += (names.empty() ? "" : ", ") + n;
  fmt::print("wrote {}: {}\n", o.out, names);
  return 0;
}

}  // namespace quadforce::cli
