#include "quadforce/sweep/merge.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>

#include "quadforce/io/files.hpp"
#include "quadforce/io/input_limits.hpp"
#include "quadforce/sweep/compare.hpp"
#include "quadforce/sweep/journal.hpp"
#include "quadforce/sweep/sweep_file.hpp"

namespace quadforce::sweep {
namespace {

namespace fs = std::filesystem;

std::string join_dirs(const std::vector<std::string>& dirs) {
  std::string s;
  for (const std::string& d : dirs) s += (s.empty() ? "" : ", ") + d;
  return s;
}

}  // namespace

ShardOutput read_shard_output(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw SweepError(fmt::format("{}: no such directory", dir));
  ShardOutput out;
  out.dir = dir;
  const std::string yaml_path = (fs::path(dir) / "sweep.yaml").string();
  const std::string csv_path = (fs::path(dir) / "results.csv").string();
  const std::string journal = (fs::path(dir) / kJournalYaml).string();
  // An unfinished sweep is not merged, even beside a complete one: which was meant is unclear.
  if (fs::exists(journal, ec)) {
    throw SweepError(fmt::format(
        "{}: an unfinished sweep ({}{}): continue it with its command and --resume{}", dir,
        journal, fs::exists(yaml_path, ec) ? ", beside a complete sweep.yaml" : ", no sweep.yaml",
        fs::exists(yaml_path, ec) ? ", or remove its partial files to merge the complete one"
                                  : ""));
  }
  // The system's reason, and a hint: a directory without these is usually not a sweep's.
  const auto read = [&](const std::string& path, std::uint64_t max_bytes, const char* name) {
    try {
      return io::read_text_file(path, max_bytes, name);
    } catch (const io::FileReadError& e) {
      throw SweepError(fmt::format("{} (not the output of a sweep?)", e.what()));
    }
  };
  out.sweep_yaml = read(yaml_path, io::kMaxYamlFileBytes, "sweep file");
  out.results_csv = read(csv_path, kMaxResultsCsvBytes, "results file");
  return out;
}

void check_merge_output(const std::string& out, const std::vector<std::string>& dirs) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  for (const std::string& dir : dirs) {
    if (fs::equivalent(out, dir, ec)) {
      throw SweepError(fmt::format(
          "--out {}: is the shard directory {} (an input of the merge); choose another directory",
          out, dir));
    }
  }
}

MergedSweep merge_shards(const std::vector<ShardOutput>& shards) {
  if (shards.empty()) throw SweepError("sweep-merge: no shard directories given");
  struct Loaded {
    const ShardOutput* output;
    SweepFile file;
  };
  std::vector<Loaded> loaded;
  for (const ShardOutput& s : shards) {
    const std::string yaml_name = s.dir + "/sweep.yaml";
    SweepFile f = read_sweep_file(s.sweep_yaml, yaml_name);
    if (!f.definition.shard) {
      throw SweepError(
          fmt::format("{}: not a shard (its sweep.yaml has shard: null): it holds a "
                      "whole sweep already",
                      s.dir));
    }
    // The rows are the shard's as it wrote them: every one, unchanged.
    check_results_record(f.results, s.results_csv, s.dir, /*rows=*/false);
    if (!f.results->complete) {
      throw SweepError(fmt::format("{}: results: complete: false (an interrupted shard); "
                                   "continue it with its command and --resume",
                                   yaml_name));
    }
    loaded.push_back({&s, std::move(f)});
  }

  // One sweep: the same runs, however each shard spelled it. The merged sweep is the first
  // shard's (the lowest index), so the directories' order does not matter.
  const Loaded& first = *std::min_element(loaded.begin(), loaded.end(), [](const Loaded& a, const Loaded& b) {
    return a.file.definition.shard->index < b.file.definition.shard->index;
  });
  for (const Loaded& l : loaded) {
    const std::string why =
        sweep_difference(first.file.definition, first.file.base, l.file.definition, l.file.base,
                         ShardMatch::kCount);
    if (!why.empty()) {
      throw SweepError(
          fmt::format("{}: a different sweep from {}: {}", l.output->dir, first.output->dir, why));
    }
  }
  std::map<std::size_t, const Loaded*> by_index;
  for (const Loaded& l : loaded) {
    const auto [it, inserted] = by_index.emplace(l.file.definition.shard->index, &l);
    if (!inserted) {
      throw SweepError(fmt::format("{}: shard {} is given twice (also {})", l.output->dir,
                                   l.file.definition.shard->text(), it->second->output->dir));
    }
  }
  SweepDefinition whole = first.file.definition;
  whole.shard.reset();
  const SweepPlan plan(whole);

  const std::size_t count = first.file.definition.shard->count;
  if (by_index.size() != count) {
    std::string missing;
    for (std::size_t i = 0; i < count; ++i) {
      if (by_index.count(i) == 0)
        missing += fmt::format("{}{}/{}", missing.empty() ? "" : ", ", i, count);
    }
    std::vector<std::string> dirs;
    for (const Loaded& l : loaded) dirs.push_back(l.output->dir);
    throw SweepError(fmt::format("missing shard{} {} of the sweep of {} (the shards given are in: "
                                 "{})",
                                 by_index.size() + 1 == count ? "" : "s", missing,
                                 plan.base_scenario().name, join_dirs(dirs)));
  }

  // Each shard's rows: its runs, all of them, in order.
  const std::string header = results_csv_header(whole);
  std::vector<std::vector<std::string_view>> rows(count);
  for (const auto& [index, l] : by_index) {
    const std::string& dir = l->output->dir;
    std::vector<std::string_view> records = csv_records(l->output->results_csv);
    if (records.empty() || records.front() != header) {
      throw SweepError(
          fmt::format("{}/results.csv: its header is not that of this sweep's "
                      "results.csv",
                      dir));
    }
    records.erase(records.begin());
    std::size_t expected = 0;
    for (std::size_t r = index; r < plan.run_count(); r += count) ++expected;
    if (records.size() != expected || l->file.results->rows != expected) {
      throw SweepError(
          fmt::format("{}/results.csv: {} rows, but shard {}/{} of this sweep has {} "
                      "runs (an interrupted shard? continue it with --resume)",
                      dir, records.size(), index, count, expected));
    }
    for (std::size_t k = 0; k < records.size(); ++k) {
      const std::size_t run = index + k * count;
      if (run_of_record(records[k]) != run || records[k].back() != '\n') {
        throw SweepError(fmt::format("{}/results.csv: row {} should be run {}", dir, k + 2, run));
      }
    }
    rows[index] = std::move(records);
  }

  MergedSweep merged;
  merged.results_csv = header;
  for (std::size_t run = 0; run < plan.run_count(); ++run) {
    merged.results_csv += rows[run % count][run / count];
  }
  merged.sweep_yaml =
      sweep_yaml(plan, ResultsRecord{true, plan.run_count(), crc32_of(merged.results_csv)});
  merged.name = plan.base_scenario().name;
  merged.runs = plan.run_count();
  merged.shards = count;
  return merged;
}

}  // namespace quadforce::sweep
