// Running sweeps: results.csv (format, statuses, independence from the thread count), stopping,
// sweep.yaml (repeats the sweep; strict), and merging shards.
#include <gtest/gtest.h>

#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/sweep/merge.hpp"
#include "quadforce/sweep/sweep_file.hpp"
#include "support/text_assertions.hpp"
#include "sweep/sweep_support.hpp"

#include <algorithm>
#include <atomic>
#include <span>
#include <string>
#include <vector>

namespace {

using quadforce::sweep::execute;
using quadforce::sweep::ExecuteOptions;
using quadforce::sweep::merge_shards;
using quadforce::sweep::parse_sweep_yaml;
using quadforce::sweep::results_csv;
using quadforce::sweep::RunStatus;
using quadforce::sweep::Shard;
using quadforce::sweep::ShardOutput;
using quadforce::sweep::sweep_yaml;
using quadforce::sweep::SweepDefinition;
using quadforce::sweep::SweepError;
using quadforce::sweep::SweepPlan;
using quadforce::sweep_test::lines_of;
using quadforce::sweep_test::output_of;
using quadforce::sweep_test::yaml_of;
using quadforce::sweep_test::results_of;
using quadforce::sweep_test::short_sweep;
using quadforce::testing_support::contains;
using quadforce::testing_support::error_message;

// The contract of results.csv (docs/sweeps.md), written out: a renamed metric fails here.
constexpr const char* kMetrics =
    "contact_time_s,force_settling_after_contact_s,force_settling_time_from_start_s,"
    "impact_peak_force_N,impact_peak_time_s,peak_force_N,peak_force_time_s,force_overshoot_N,"
    "contact_losses,force_error_zero_crossings,force_rms_error_N,rotor_saturation_s,"
    "final_force_N,final_z_m,max_penetration_m,max_tilt_rad,yaw_rmse_rad,tool_lateral_drift_m,"
    "slip_time_s,plane0_peak_force_N,plane0_max_penetration_m,plane1_peak_force_N,"
    "plane1_max_penetration_m,plane2_peak_force_N,plane2_max_penetration_m,steps,"
    "diverged_time_s";

/// A sweep with a grid and a random param: 3 x 4 = 12 runs.
SweepDefinition mixed_sweep() {
  SweepDefinition d =
      short_sweep({"vehicle.mass=0.9,1,1.1", "environment.surface.stiffness=uniform:500:5000"},
                  {"duration=0.3", "initial.position=[0, 0, 5.001]"});
  d.samples = 4;
  d.seed = 7;
  return d;
}

TEST(SweepRun, ResultsCsvFormat) {
  const SweepPlan plan(
      short_sweep({"vehicle.mass=1,1.2"}, {"duration=0.5", "initial.position=[0, 0, 5.001]"}));
  const std::string csv = results_of(plan, 1);
  const std::vector<std::string> lines = lines_of(csv);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], std::string("run,vehicle.mass,") + kMetrics + ",status,message");
  EXPECT_EQ(csv.back(), '\n');
  EXPECT_EQ(csv.find('\r'), std::string::npos);
  // Each row agrees with a run of the same scenario, number for number.
  for (std::size_t r = 0; r < 2; ++r) {
    const quadforce::Scenario s = plan.scenario(r);
    quadforce::PaperController commander(paper_controller_params(s));
    const quadforce::RunSummary m = quadforce::Simulator(s).run(commander, nullptr);
    ASSERT_TRUE(m.contact_time_s.has_value());  // starts 1 mm into the ceiling
    const auto f = [](const std::optional<double>& x) {
      return x ? quadforce::sweep::format_number(*x) : std::string();
    };
    const std::string expected =
        std::to_string(r) + "," + (r == 0 ? "1" : "1.2") + "," + f(m.contact_time_s) + "," +
        f(m.force_settling_after_contact_s) + "," + f(m.force_settling_time_from_start_s) +
        "," + f(m.impact_peak_force_N) + "," + f(m.impact_peak_time_s) + "," +
        f(m.peak_force_N) + "," + f(m.peak_force_time_s) + "," + f(m.force_overshoot_N) + "," +
        std::to_string(m.contact_losses) + "," + std::to_string(m.force_error_zero_crossings) +
        "," + f(m.force_rms_error_N) + "," + f(m.rotor_saturation_s) + "," +
        f(m.final_force_N) + "," + f(m.final_z_m) + "," + f(m.max_penetration_m) + "," +
        f(m.max_tilt_rad) + "," + f(m.yaw_rmse_rad) + "," + f(m.tool_lateral_drift_m) + "," +
        f(m.slip_time_s) + ",,,,,,," + std::to_string(m.physics_steps) +
        ",," + quadforce::status_name(m.status) + ",";
    EXPECT_EQ(lines[r + 1], expected);
  }
}

TEST(SweepRun, DivergedAndRejectedRunsAreRows) {
  // 10 ms control with the Table 2 roll gains is unstable (see tests/cli): that run diverges.
  // A negative mass is rejected by the loader, as --set would be.
  const SweepPlan plan(short_sweep({"control_dt=0.001,0.01", "vehicle.mass=-1,1"},
                                   {"duration=0.5", "initial.attitude=[0.01,0,0]"}));
  const auto results = execute(plan, ExecuteOptions{});
  ASSERT_EQ(results.outcomes.size(), 4u);
  EXPECT_FALSE(results.interrupted());
  EXPECT_EQ(results.outcomes[0].status, RunStatus::kRejected);
  // 0.5 s of the climb toward the ceiling at 5 m never touches it: a force task without contact.
  EXPECT_EQ(results.outcomes[1].status, RunStatus::kNoContact);
  EXPECT_EQ(results.outcomes[2].status, RunStatus::kRejected);
  EXPECT_EQ(results.outcomes[3].status, RunStatus::kDiverged);
  const std::vector<std::string> lines = lines_of(results_csv(plan, results.outcomes));
  ASSERT_EQ(lines.size(), 5u);
  const std::string empty_metrics(27, ',');
  EXPECT_EQ(lines[1], "0,0.001,-1" + empty_metrics +
                          ",rejected,\"--set vehicle.mass=-1: vehicle.mass: expected a number in "
                          "(0, 1000) (kg; a heavier value suggests grams), got -1\"");
  EXPECT_TRUE(contains(lines[2], ",500,,no_contact,"));
  // The diverged run keeps its metrics up to the divergence: its steps, and the time of the
  // divergence, steps x physics_dt (1 ms), in diverged_time_s.
  const quadforce::RunSummary& d = results.outcomes[3].summary;
  ASSERT_TRUE(d.diverged_time_s.has_value());
  EXPECT_NEAR(double(d.physics_steps) * 1e-3, *d.diverged_time_s, 1e-9);
  EXPECT_TRUE(quadforce::testing_support::starts_with(lines[4], "3,0.01,1,"));
  EXPECT_TRUE(contains(lines[4], "," + std::to_string(d.physics_steps) + "," +
                                     quadforce::sweep::format_number(*d.diverged_time_s) +
                                     ",diverged,\"simulation diverged at t = "));
  EXPECT_TRUE(contains(lines[4], "exceeds envelope."));
}

TEST(SweepRun, RunsThatShareLanesGiveTheRowsOfRunsAlone) {
  // Lag or none, two ceilings, a stable and a diverging control period: 8 runs.
  const SweepPlan plan(short_sweep({"vehicle.rotor.time_constant=0,0.02",
                                    "environment.surface.stiffness=500,3000",
                                    "control_dt=0.001,0.01"},
                                   {"duration=0.5", "initial.attitude=[0.01,0,0]"}));
  std::vector<quadforce::sweep::RunOutcome> alone;
  for (std::size_t r = 0; r < 8; ++r) alone.push_back(quadforce::sweep::run_one(plan, r));
  // Groups of four as the workers take them, and groups that mix lag and no lag, so that two
  // runs share lanes and two run alone.
  for (const std::vector<std::size_t>& groups : {std::vector<std::size_t>{0, 1, 2, 3, 4, 5, 6, 7},
                                                 std::vector<std::size_t>{0, 4, 1, 5, 2, 6, 3, 7}}) {
    std::vector<quadforce::sweep::RunOutcome> together(8);
    for (std::size_t g = 0; g < 8; g += 4) {
      const std::span<const std::size_t> runs(groups.data() + g, 4);
      const std::vector<quadforce::sweep::RunOutcome> outcomes =
          quadforce::sweep::run_several(plan, runs);
      ASSERT_EQ(outcomes.size(), 4u);
      for (std::size_t i = 0; i < 4; ++i) together[runs[i]] = outcomes[i];
    }
    EXPECT_EQ(results_csv(plan, together), results_csv(plan, alone));
  }
  const auto count = [&](RunStatus status) {
    return std::count_if(alone.begin(), alone.end(),
                         [&](const auto& o) { return o.status == status; });
  };
  // Both outcomes are among the compared rows (10 ms control diverges without lag; 0.5 s of
  // the climb does not reach the ceiling).
  EXPECT_GT(count(RunStatus::kNoContact), 0);
  EXPECT_GT(count(RunStatus::kDiverged), 0);
}

TEST(SweepRun, CsvQuoting) {
  using quadforce::sweep::csv_field;
  EXPECT_EQ(csv_field("plain"), "plain");
  EXPECT_EQ(csv_field(""), "");
  EXPECT_EQ(csv_field("", true), "");
  EXPECT_EQ(csv_field("plain", true), "\"plain\"");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  // A value with commas (a flow list) is quoted in its column.
  const SweepPlan plan(short_sweep({"initial.attitude=[0.01,0,0],[0,0,0]"}));
  const std::vector<std::string> lines = lines_of(results_of(plan, 1));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_TRUE(quadforce::testing_support::starts_with(lines[1], "0,\"[0.01,0,0]\","));
  EXPECT_TRUE(quadforce::testing_support::starts_with(lines[2], "1,\"[0,0,0]\","));
}

TEST(SweepRun, ResultsDoNotDependOnTheThreadCount) {
  const SweepPlan plan(mixed_sweep());
  const std::string one = results_of(plan, 1);
  EXPECT_EQ(lines_of(one).size(), 13u);
  EXPECT_EQ(one, results_of(plan, 2));
  EXPECT_EQ(one, results_of(plan, 5));
  EXPECT_EQ(one, results_of(plan, 64));  // more threads than runs
}

TEST(SweepRun, StoppingKeepsTheFinishedRunsInOrder) {
  // Stopped before the start: nothing runs.
  const SweepPlan plan(mixed_sweep());
  std::atomic<bool> stop{true};
  ExecuteOptions options;
  options.threads = 2;
  options.stop = &stop;
  const auto none = execute(plan, options);
  EXPECT_TRUE(none.outcomes.empty());
  EXPECT_EQ(none.planned, 12u);
  EXPECT_TRUE(none.interrupted());

  // Stopped at the first progress report: the finished runs are the first ones.
  auto d = short_sweep({"vehicle.mass=uniform:0.9:1.1"}, {"duration=0.05"});
  d.samples = 5000;
  const SweepPlan many(d);
  std::atomic<bool> later{false};
  options.stop = &later;
  options.progress_period = std::chrono::milliseconds(1);
  std::size_t calls = 0;
  options.progress = [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 5000u);
    EXPECT_LE(done, total);
    ++calls;
    later = true;
  };
  const auto some = execute(many, options);
  EXPECT_GE(calls, 2u);  // the report that stopped it, and the last one
  EXPECT_TRUE(some.interrupted()) << "all 5000 runs finished before the first report";
  for (std::size_t i = 0; i < some.outcomes.size(); ++i) EXPECT_EQ(some.outcomes[i].run, i);
  // Those rows are the whole sweep's first rows.
  const std::string partial = results_csv(many, some.outcomes);
  const std::vector<std::string> rows = lines_of(partial);
  EXPECT_EQ(rows.size(), some.outcomes.size() + 1);
}

std::vector<ShardOutput> run_shards(SweepDefinition d, std::size_t count) {
  std::vector<ShardOutput> shards;
  for (std::size_t i = 0; i < count; ++i) {
    d.shard = Shard{i, count};
    const SweepPlan plan(d);
    shards.push_back(output_of("shard-" + std::to_string(i), plan, 2));
  }
  return shards;
}

TEST(SweepShards, MergedShardsEqualTheWholeSweep) {
  const SweepDefinition d = mixed_sweep();
  const SweepPlan whole(d);
  const std::string whole_csv = results_of(whole, 2);
  std::vector<ShardOutput> shards = run_shards(d, 3);
  EXPECT_EQ(lines_of(shards[1].results_csv).size(), 5u);  // runs 1, 4, 7, 10
  EXPECT_TRUE(contains(shards[1].sweep_yaml, "shard: \"1/3\"\n"));
  // In any order.
  std::swap(shards[0], shards[2]);
  const auto merged = merge_shards(shards);
  EXPECT_EQ(merged.results_csv, whole_csv);
  EXPECT_EQ(merged.sweep_yaml, yaml_of(whole, whole_csv));
  EXPECT_TRUE(contains(merged.sweep_yaml, "shard: null\n"));
  EXPECT_EQ(merged.runs, 12u);
  EXPECT_EQ(merged.shards, 3u);
  EXPECT_EQ(merged.name, "paper-force");
  // More shards than runs: the empty shards merge too.
  const auto sparse = merge_shards(run_shards(d, 16));
  EXPECT_EQ(sparse.results_csv, whole_csv);
}

TEST(SweepShards, MergeErrors) {
  const SweepDefinition d = mixed_sweep();
  const std::vector<ShardOutput> shards = run_shards(d, 3);
  const auto merge_error = [](const std::vector<ShardOutput>& s) {
    return error_message<SweepError>([&] { merge_shards(s); }).value_or("(merged)");
  };
  EXPECT_TRUE(contains(merge_error({shards[0], shards[2]}),
                       "missing shard 1/3 of the sweep of paper-force (the shards given are in: "
                       "shard-0, shard-2)"));
  EXPECT_TRUE(contains(merge_error({shards[1]}), "missing shards 0/3, 2/3"));
  std::vector<ShardOutput> twice{shards[0], shards[1], shards[1], shards[2]};
  twice[2].dir = "copy-of-1";
  EXPECT_EQ(merge_error(twice), "copy-of-1: shard 1/3 is given twice (also shard-1)");

  SweepDefinition other = d;
  other.seed = 8;
  std::vector<ShardOutput> mixed{shards[0], run_shards(other, 3)[1], shards[2]};
  mixed[1].dir = "other-1";
  EXPECT_EQ(merge_error(mixed), "other-1: a different sweep from shard-0: seed 8 instead of 7");
  SweepDefinition more = d;
  more.samples = 5;
  mixed[1] = run_shards(more, 3)[1];
  EXPECT_TRUE(contains(merge_error(mixed),
                       "shard-1: a different sweep from shard-0: samples 5 "
                       "instead of 4"));
  mixed[1] = run_shards(d, 4)[1];
  EXPECT_TRUE(contains(merge_error(mixed),
                       "shard-1: a different sweep from shard-0: 4 shards "
                       "instead of 3"));
  SweepDefinition longer = d;
  longer.base.overrides[0] = "duration=0.4";
  mixed[1] = run_shards(longer, 3)[1];
  EXPECT_EQ(merge_error(mixed),
            "shard-1: a different sweep from shard-0: the base scenario resolves to duration: 0.4 "
            "instead of duration: 0.3");
  // Overrides spelled otherwise are the same sweep; another override that happens to resolve
  // to the same base is not (it could change what follows a swept key).
  SweepDefinition spelled = d;
  spelled.base.overrides = {"duration=0.30", "initial.position=[0,0,5.001e0]"};
  mixed[1] = run_shards(spelled, 3)[1];
  EXPECT_EQ(merge_shards(mixed).results_csv, results_of(SweepPlan(d), 1));
  SweepDefinition explicit_gravity = d;
  explicit_gravity.base.overrides.push_back("gravity=9.81");
  mixed[1] = run_shards(explicit_gravity, 3)[1];
  EXPECT_EQ(merge_error(mixed),
            "shard-1: a different sweep from shard-0: other base overrides: --set duration=0.3 "
            "--set initial.position=[0, 0, 5.001] --set gravity=9.81 instead of --set "
            "duration=0.3 --set initial.position=[0, 0, 5.001]");

  // Rows changed after the sweep wrote them: the CRC-32 in sweep.yaml no longer matches.
  std::vector<ShardOutput> cut = shards;
  const std::size_t ok = cut[1].results_csv.find(",,ok,");  // after a row's steps
  ASSERT_NE(ok, std::string::npos);
  cut[1].results_csv[ok - 1] = cut[1].results_csv[ok - 1] == '0' ? '1' : '0';
  EXPECT_EQ(merge_error(cut),
            "shard-1/results.csv: does not match the CRC-32 recorded in shard-1/sweep.yaml (the "
            "file was changed or damaged after the sweep wrote it); run the sweep (or the shard) again");
  // A shard whose files agree but hold too few rows, or rows out of order.
  SweepDefinition one = d;
  one.shard = Shard{1, 3};
  const SweepPlan shard_1(one);
  const std::vector<std::string> lines = lines_of(shards[1].results_csv);
  const auto consistent = [&](const std::string& csv) {
    return ShardOutput{"shard-1", yaml_of(shard_1, csv), csv};
  };
  cut[1] = consistent(lines[0] + "\n" + lines[1] + "\n");
  EXPECT_TRUE(contains(merge_error(cut),
                       "shard-1/results.csv: 1 rows, but shard 1/3 of this sweep "
                       "has 4 runs (an interrupted shard? continue it with --resume)"));
  cut[1] = consistent(lines[0] + "\n" + lines[2] + "\n" + lines[1] + "\n" + lines[3] + "\n" +
                      lines[4] + "\n");
  EXPECT_TRUE(contains(merge_error(cut), "shard-1/results.csv: row 2 should be run 1"));
  cut[1] = consistent("run,x\n");
  EXPECT_TRUE(
      contains(merge_error(cut), "shard-1/results.csv: its header is not that of this sweep"));
  // An interrupted shard's record, and one of an older quadforce without a record.
  cut[1] = shards[1];
  const auto edit = [](std::string text, const std::string& from, const std::string& to) {
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  cut[1].sweep_yaml = edit(cut[1].sweep_yaml, "  complete: true", "  complete: false");
  EXPECT_TRUE(contains(merge_error(cut), "shard-1/sweep.yaml: results: complete: false (an "
                                         "interrupted shard); continue it with its command and "
                                         "--resume"));
  const std::size_t from = shards[1].sweep_yaml.find("results:");
  const std::size_t to = shards[1].sweep_yaml.find("scenario:");
  cut[1].sweep_yaml = shards[1].sweep_yaml.substr(0, from) + shards[1].sweep_yaml.substr(to);
  EXPECT_TRUE(contains(merge_error(cut), "shard-1/sweep.yaml: no results: record"));

  // A whole sweep is not a shard.
  const SweepPlan whole(d);
  EXPECT_TRUE(contains(merge_error({output_of("whole", whole, 1)}),
                       "whole: not a shard (its sweep.yaml has shard: null)"));
  EXPECT_TRUE(contains(merge_error({}), "no shard directories"));
}

TEST(SweepFile, RepeatsTheSweepExactly) {
  SweepDefinition d = mixed_sweep();
  const SweepPlan plan(d);
  const std::string yaml = sweep_yaml(plan, {true, 12, 0x1234abcd});
  EXPECT_TRUE(quadforce::sweep::is_sweep_file(yaml));
  const quadforce::sweep::SweepFile file = quadforce::sweep::read_sweep_file(yaml, "dir/sweep.yaml");
  EXPECT_EQ(file.results, (quadforce::sweep::ResultsRecord{true, 12, 0x1234abcd}));
  const SweepPlan again(file.definition);
  EXPECT_EQ(sweep_yaml(again, *file.results), yaml);
  EXPECT_EQ(results_of(again, 2), results_of(plan, 1));

  // What it holds.
  for (const char* part :
       {"sweep_version: 1\n", "  - key: \"vehicle.mass\"\n    spec: \"0.9,1,1.1\"\n",
        "    spec: \"uniform:500:5000\"\n", "samples: 4\n", "seed: 7\n", "shard: null\n",
        "\n  complete: true\n  rows: 12\n  crc32: \"1234abcd\"\n",
        "scenario:\n", "  name: paper-force\n", "  duration: 0.3  # s\n", "base:\n",
        "  origin: \"scenarios/paper-force.yaml (built-in)\"\n", "    - \"duration=0.3\"\n",
        "  text: |2\n"}) {
    EXPECT_TRUE(contains(yaml, part));
  }
  // Scenarios are not sweep files.
  EXPECT_FALSE(quadforce::sweep::is_sweep_file(d.base.text));
  EXPECT_FALSE(quadforce::sweep::is_sweep_file("[unclosed"));
  EXPECT_FALSE(quadforce::sweep::is_sweep_file(""));
}

TEST(SweepFile, DerivedDefaultsAndMessagesRepeatToo) {
  // A file without output.dt: each run's output.dt follows its control_dt, as with --set, and
  // a rejected run's message names the file's line, in the repeat as well.
  SweepDefinition d;
  d.base = {"my.yaml",
            "my",
            "duration: 0.1\nphysics_dt: 0.001\ncontrol_dt: 0.002\nreferences:\n  z: 1\n",
            {}};
  d.params.push_back(quadforce::sweep::parse_param("physics_dt=0.001,0.003"));
  d.params.push_back(quadforce::sweep::parse_param("control_dt=0.001,0.004"));
  const SweepPlan plan(d);
  EXPECT_EQ(plan.scenario(1).time.output_dt_s, 0.004);
  const std::string csv = results_of(plan, 1);
  EXPECT_TRUE(contains(csv, "2,0.003,0.001" + std::string(27, ',') + ",rejected,\"")) << csv;
  const SweepPlan again(parse_sweep_yaml(sweep_yaml(plan, {}), "elsewhere/sweep.yaml"));
  EXPECT_EQ(results_of(again, 2), csv);
}

TEST(SweepFile, BaseTextsOfAnyShapeRoundTrip) {
  const std::string scenario =
      "duration: 0.1\nphysics_dt: 0.001\ncontrol_dt: 0.001\nreferences:\n  z: 1\n";
  for (const std::string& text :
       {scenario, scenario.substr(0, scenario.size() - 1), scenario + "\n\n",
        "  # indented\n" + scenario, "\n# leading empty line\n" + scenario,
        scenario + "# trailing spaces   \n", scenario + "# crlf\r\n", "# tab\t\n" + scenario}) {
    SCOPED_TRACE(text);
    SweepDefinition d;
    d.base = {"odd.yaml", "odd", text, {}};
    d.params.push_back(quadforce::sweep::parse_param("vehicle.mass=1,2"));
    const SweepPlan plan(d);
    const SweepDefinition back = parse_sweep_yaml(sweep_yaml(plan, {}), "s.yaml");
    EXPECT_EQ(back.base, d.base);
  }
}

TEST(SweepFile, StrictReading) {
  const SweepPlan plan(mixed_sweep());
  const std::string yaml = sweep_yaml(plan, {true, 12, 0xfe});
  const auto error_of = [](const std::string& text) {
    return error_message<SweepError>([&] { parse_sweep_yaml(text, "s.yaml"); }).value_or("(read)");
  };
  const auto line_of = [&](const std::string& part) {
    const std::size_t at = yaml.find(part);
    return std::to_string(1 + std::count(yaml.begin(), yaml.begin() + static_cast<long>(at), '\n'));
  };
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = yaml;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  EXPECT_EQ(error_of(replaced("seed: 7\n", "seed: 7\nthreads: 4\n")),
            "s.yaml:" + line_of("shard:") +
                ": threads: unknown key 'threads'; the keys here are: "
                "sweep_version, params, samples, seed, shard, results, scenario, base");
  EXPECT_EQ(error_of(replaced("sweep_version: 1", "sweep_version: 2")),
            "s.yaml:" + line_of("sweep_version") +
                ": sweep_version: expected 1 (the version this "
                "quadforce reads), got '2'");
  EXPECT_EQ(error_of(replaced("seed: 7", "seed: -7")),
            "s.yaml:" + line_of("seed: 7") +
                ": seed: expected a whole number from 0 to "
                "18446744073709551615, got '-7'");
  EXPECT_EQ(error_of(replaced("samples: 4", "samples: 0")),
            "s.yaml:" + line_of("samples: 4") +
                ": samples: expected a whole number from 1 to "
                "10000000, got '0'");
  EXPECT_EQ(error_of(replaced("shard: null", "shard: 3/3")),
            "s.yaml:" + line_of("shard: null") +
                ": shard: expected i/N with whole numbers 0 <= i < "
                "N (run the indices with index % N == i), got '3/3'");
  EXPECT_TRUE(contains(error_of(replaced("    spec: \"0.9,1,1.1\"", "    spec: \"0.9,,1.1\"")),
                       "s.yaml:" + line_of("  - key: \"vehicle.mass\"") +
                           ": params[0]: --param "
                           "vehicle.mass=0.9,,1.1: item 2 of 3 in the list is empty"));
  EXPECT_TRUE(contains(error_of(replaced("    spec: \"0.9,1,1.1\"", "    step: \"0.9,1,1.1\"")),
                       "params[0].step: unknown key 'step'; the keys here are: key, spec"));
  EXPECT_TRUE(
      contains(error_of(replaced("  default_name:", "  name:")), "base.name: unknown key 'name'"));
  EXPECT_TRUE(contains(error_of(replaced("sweep_version: 1\n", "")), ": sweep_version: missing"));
  EXPECT_TRUE(contains(error_of(yaml + "seed: 8\n"), "seed: duplicate key"));
  EXPECT_TRUE(contains(error_of("sweep_version: 1\nparams: [\n"), "s.yaml:3: malformed YAML"));
  // The results record.
  EXPECT_EQ(error_of(replaced("  complete: true", "  complete: yes")),
            "s.yaml:" + line_of("  complete:") + ": results.complete: expected true or false");
  EXPECT_EQ(error_of(replaced("  crc32: \"000000fe\"", "  crc32: \"fe\"")),
            "s.yaml:" + line_of("  crc32:") +
                ": results.crc32: expected 8 hexadecimal digits (0-9, a-f), got 'fe'");
  EXPECT_TRUE(contains(error_of(replaced("  rows: 12\n", "")), "results.rows: missing"));
  EXPECT_TRUE(contains(error_of(replaced("  rows: 12\n", "  rows: 12\n  file: x\n")),
                       "results.file: unknown key 'file'; the keys here are: complete, rows, crc32"));
  // The resolved scenario is for reading: an edit there is refused, not silently ignored.
  EXPECT_TRUE(contains(error_of(replaced("  duration: 0.3", "  duration: 0.4")),
                       "s.yaml:" + line_of("scenario:") +
                           ": scenario: is not the scenario that "
                           "base.text with base.overrides resolves to"));
}

}  // namespace

TEST(SweepRun, AToolAwayFromTheCentreRunsAloneWithTheMetricsOfItsRun) {
  // Lanes implement the contact of a tool at the centre of gravity: a sweep of an offset tool
  // runs each run alone (it once handed them to the lanes, which refused the batch).
  quadforce::sweep::SweepDefinition d;
  d.base = quadforce::sweep::BaseScenario::from(
      *quadforce::io::builtin_source("press-offset-tool"), {"duration=12"});
  d.params.push_back(quadforce::sweep::parse_param("environment.surface.stiffness=500,1000,2000"));
  const SweepPlan plan(d);
  quadforce::sweep::ExecuteOptions options;
  options.threads = 1;
  const quadforce::sweep::SweepResults results = quadforce::sweep::execute(plan, options);
  ASSERT_EQ(results.outcomes.size(), 3u);
  for (std::size_t r = 0; r < 3; ++r) {
    const quadforce::Scenario s = plan.scenario(r);
    quadforce::PaperController c(paper_controller_params(s));
    const quadforce::RunSummary alone = quadforce::Simulator(s).run(c, nullptr);
    const quadforce::RunSummary& swept = results.outcomes[r].summary;
    EXPECT_EQ(results.outcomes[r].status, RunStatus::kOk) << results.outcomes[r].message;
    EXPECT_EQ(swept.tool_lateral_drift_m, alone.tool_lateral_drift_m) << "run " << r;
    EXPECT_EQ(swept.peak_force_N, alone.peak_force_N) << "run " << r;
    EXPECT_EQ(swept.final_z_m, alone.final_z_m) << "run " << r;
  }
}
