// The journal of a sweep in progress (rows on disk as they finish, checkpoints that vouch for
// them), resuming from it (execute's skip), and what makes two definitions the same sweep.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "quadforce/io/files.hpp"
#include "quadforce/sweep/compare.hpp"
#include "quadforce/sweep/journal.hpp"
#include "quadforce/sweep/sweep_file.hpp"
#include "support/command_fixture.hpp"
#include "support/text_assertions.hpp"
#include "sweep/sweep_support.hpp"

namespace {

namespace fs = std::filesystem;
using quadforce::io::OutputError;
using quadforce::sweep::checkpointed_rows;
using quadforce::sweep::crc32_of;
using quadforce::sweep::execute;
using quadforce::sweep::ExecuteOptions;
using quadforce::io::OutputDir;
using quadforce::sweep::Journal;
using quadforce::sweep::KeptRows;
using quadforce::sweep::read_sweep_file;
using quadforce::sweep::results_csv;
using quadforce::sweep::results_csv_header;
using quadforce::sweep::RunOutcome;
using quadforce::sweep::Shard;
using quadforce::sweep::ShardMatch;
using quadforce::sweep::sweep_difference;
using quadforce::sweep::SweepDefinition;
using quadforce::sweep::SweepError;
using quadforce::sweep::SweepPlan;
using quadforce::sweep_test::results_of;
using quadforce::sweep_test::short_sweep;
using quadforce::testing_support::contains;
using quadforce::testing_support::error_message;
using quadforce::testing_support::read_file;
using quadforce::testing_support::write_file;

SweepDefinition small_sweep() {
  SweepDefinition d = short_sweep({"vehicle.mass=uniform:0.9:1.1"}, {"duration=0.1"});
  d.samples = 10;
  d.seed = 4;
  return d;
}

std::vector<RunOutcome> all_outcomes(const SweepPlan& plan) {
  ExecuteOptions options;
  options.threads = 2;
  return execute(plan, options).outcomes;
}

class JournalTest : public quadforce::testing_support::TempDirTest {
 protected:
  /// The record that the journal's sweep.partial.yaml holds now.
  quadforce::sweep::ResultsRecord record() const {
    const std::string yaml = read_file(path("out/sweep.partial.yaml"));
    return *read_sweep_file(yaml, "out/sweep.partial.yaml").results;
  }
  std::string kept_or_error(const SweepPlan& plan, const std::string& csv) const {
    try {
      return checkpointed_rows(plan, csv, record(), "j.csv", "j.yaml").text;
    } catch (const SweepError& e) {
      return std::string("error: ") + e.what();
    }
  }
};

TEST_F(JournalTest, CheckpointedRowsAreKeptAndWhatFollowsIsDropped) {
  const SweepPlan plan(small_sweep());
  const std::vector<RunOutcome> outcomes = all_outcomes(plan);
  const std::string whole = results_csv(plan, outcomes);
  {
    OutputDir out(path("out").string());
    Journal journal(out);
    journal.start(plan, KeptRows{results_csv_header(plan.definition()), 0});
    EXPECT_EQ(record(), (quadforce::sweep::ResultsRecord{
                            false, 0, crc32_of(results_csv_header(plan.definition()))}));
    for (std::size_t i = 0; i < 4; ++i) journal.append(outcomes[i]);
    journal.flush();  // the first rows: checkpointed at once
    EXPECT_EQ(record().rows, 4u);
    for (std::size_t i = 4; i < 7; ++i) journal.append(outcomes[i]);
    journal.flush(std::chrono::hours(1));  // written, not checkpointed
    EXPECT_EQ(record().rows, 4u);
    EXPECT_EQ(read_file(path("out/results.partial.csv")),
              results_csv(plan, {outcomes.begin(), outcomes.begin() + 7}));
    EXPECT_EQ(journal.text(), read_file(path("out/results.partial.csv")));
    EXPECT_EQ(journal.crc32(), crc32_of(journal.text()));
  }
  const std::string first_four = results_csv(plan, {outcomes.begin(), outcomes.begin() + 4});
  std::string csv = read_file(path("out/results.partial.csv"));
  EXPECT_EQ(kept_or_error(plan, csv), first_four);
  EXPECT_EQ(kept_or_error(plan, csv + "7,1.0"), first_four);  // a line cut short

  // What the checkpoint vouches for must be there, unchanged, and this sweep's.
  EXPECT_EQ(kept_or_error(plan, first_four.substr(0, first_four.size() - 5)),
            "error: j.csv: 3 whole rows, but j.yaml records 4 checkpointed (the file was cut "
            "short or changed); remove both files to start the sweep again");
  std::string edited = csv;
  char& digit = edited[edited.find("\n2,") + 5];  // a digit of run 2's value (d.ddd)
  digit = digit == '9' ? '8' : '9';
  EXPECT_EQ(kept_or_error(plan, edited),
            "error: j.csv: its first 4 rows do not match the CRC-32 in j.yaml (the file was "
            "changed or damaged); remove both files to start the sweep again");
  SweepDefinition other = small_sweep();
  other.params[0].key = "gravity";
  EXPECT_TRUE(contains(kept_or_error(SweepPlan(other), csv),
                       "error: j.csv: its header is not that of the sweep in j.yaml"));

  // Resumed: the kept rows stay, the rows after them are cut off, and the rest appended gives
  // the uninterrupted results.
  {
    OutputDir out(path("out").string());
    Journal journal(out);
    journal.start(plan, checkpointed_rows(plan, csv, record(), "j.csv", "j.yaml"));
    EXPECT_EQ(read_file(path("out/results.partial.csv")), first_four);
    EXPECT_EQ(journal.kept_rows(), 4u);
    for (std::size_t i = 4; i < outcomes.size(); ++i) journal.append(outcomes[i]);
    journal.checkpoint();
    EXPECT_EQ(read_file(path("out/results.partial.csv")), whole);
    EXPECT_EQ(record(), (quadforce::sweep::ResultsRecord{false, 10, crc32_of(whole)}));
    journal.remove();
  }
  // The journal's files are gone, and the directory's claim with them.
  EXPECT_TRUE(fs::is_empty(path("out")));
}

TEST_F(JournalTest, OneSweepAtATimeAndNothingLeftByAnEarlyError) {
  // The journal writes into a claimed directory: a second sweep into it fails at its claim.
  const SweepPlan plan(small_sweep());
  {
    OutputDir out(path("out").string());
    Journal first(out);
    first.start(plan, KeptRows{results_csv_header(plan.definition()), 0});
    EXPECT_TRUE(contains(
        error_message<OutputError>([&] { OutputDir second(path("out").string()); }).value_or(""),
        path("out").string() + ": another quadforce process is writing into it (pid "));
  }
  // Opened and not started (an error before the first run): what it created goes again.
  {
    OutputDir out(path("a/b/c").string());
    Journal unused(out);
  }
  EXPECT_FALSE(fs::exists(path("a")));
  fs::create_directory(path("mine"));
  write_file(path("mine/keep.txt"), "x");
  {
    OutputDir out(path("mine").string());
    Journal unused(out);
  }
  EXPECT_EQ(quadforce::testing_support::names_in(path("mine")), std::set<std::string>{"keep.txt"});
  write_file(path("file"), "x");
  EXPECT_TRUE(contains(
      error_message<OutputError>([&] { OutputDir out(path("file").string()); }).value_or(""),
      "file: exists and is not a directory"));
}

TEST(SweepResumeRuns, SkippedRunsAreNotRunAndTheRestFollowInOrder) {
  SweepDefinition d = small_sweep();
  d.shard = Shard{1, 2};
  const SweepPlan plan(d);
  const std::vector<RunOutcome> all = all_outcomes(plan);
  ExecuteOptions options;
  options.threads = 2;
  options.skip = 2;
  std::vector<std::size_t> finished;
  options.finished = [&](const RunOutcome& o) { finished.push_back(o.run); };
  std::size_t last_done = 0;
  options.progress = [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 5u);
    last_done = done;
  };
  const auto results = execute(plan, options);
  EXPECT_EQ(results.skipped, 2u);
  EXPECT_EQ(results.planned, 5u);
  EXPECT_EQ(results.done(), 5u);
  EXPECT_FALSE(results.interrupted());
  EXPECT_EQ(last_done, 5u);
  EXPECT_EQ(finished, (std::vector<std::size_t>{5, 7, 9}));  // runs 1, 3 were done
  ASSERT_EQ(results.outcomes.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(quadforce::sweep::results_row(plan, results.outcomes[i]),
              quadforce::sweep::results_row(plan, all[i + 2]));
  }
}

TEST(SweepResumeRuns, ACallbackThatThrowsStopsTheSweepAndIsRethrown) {
  // A journal that cannot be written throws from `finished` on the calling thread while the
  // workers run: the sweep stops, the workers end, and the error comes out of execute.
  SweepDefinition d = small_sweep();
  d.samples = 400;
  const SweepPlan plan(d);
  for (int which = 0; which < 2; ++which) {
    ExecuteOptions options;
    options.threads = 2;
    options.progress_period = std::chrono::milliseconds(1);
    std::size_t calls = 0;
    const auto fail = [&calls] {
      ++calls;
      throw OutputError("out/results.partial.csv: cannot write: No space left on device");
    };
    if (which == 0) {
      options.finished = [&](const RunOutcome&) { fail(); };
    } else {
      options.progress = [&](std::size_t, std::size_t) { fail(); };
    }
    EXPECT_EQ(error_message<OutputError>([&] { execute(plan, options); }),
              "out/results.partial.csv: cannot write: No space left on device");
    EXPECT_EQ(calls, 1u);
  }
}

TEST(SweepCompare, SpellingDoesNotMakeAnotherSweep) {
  const auto diff = [](const SweepDefinition& a, const SweepDefinition& b,
                       ShardMatch m = ShardMatch::kCount) {
    return sweep_difference(a, SweepPlan(a).base_scenario(), b, SweepPlan(b).base_scenario(), m);
  };
  SweepDefinition a = short_sweep({"vehicle.mass=1,2", "gravity=uniform:9:10"},
                                  {"duration=0.1", "initial.position=[0, 0, 5.001]"});
  a.samples = 2;
  a.base.origin = "pf.yaml";
  SweepDefinition b = a;
  b.base.origin = "/home/me/./pf.yaml";
  b.params[0] = quadforce::sweep::parse_param("vehicle.mass=1.0,2e0");
  b.params[1] = quadforce::sweep::parse_param("gravity=uniform:9.0:1e1");
  b.base.overrides = {"duration=0.10", "initial.position=[0,0,5.0010]"};
  EXPECT_EQ(diff(a, b), "");

  SweepDefinition c = b;
  c.params[0] = quadforce::sweep::parse_param("vehicle.mass=1,3");
  EXPECT_EQ(diff(a, c),
            "params --param vehicle.mass=1,3 --param gravity=uniform:9.0:1e1 instead of --param "
            "vehicle.mass=1,2 --param gravity=uniform:9:10");
  c = b;
  c.shard = Shard{0, 2};
  SweepDefinition a2 = a;
  a2.shard = Shard{1, 2};
  EXPECT_EQ(diff(a2, c), "");
  EXPECT_EQ(diff(a2, c, ShardMatch::kCountAndIndex), "shard 0/2 instead of 1/2");
  EXPECT_EQ(diff(a, c, ShardMatch::kCountAndIndex), "shard 0/2 instead of none");
  c = b;
  c.base.overrides.push_back("environment.surface.stiffness=2000");
  EXPECT_EQ(diff(a, c),
            "the base scenario resolves to environment.surface.stiffness: 2000 instead of "
            "environment.surface.stiffness: 1000");
  c = b;
  c.base.text = "# another comment\n" + c.base.text;
  EXPECT_TRUE(contains(diff(a, c), "the base scenario's text differs at line 1 (of "
                                   "/home/me/./pf.yaml and pf.yaml): it resolves to the same "
                                   "scenario, but the runs may not"));
}

}  // namespace
