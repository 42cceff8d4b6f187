#include "quadforce/sweep/sweep.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <sched.h>

#include "quadforce/kinds/controller_registry.hpp"

namespace quadforce::sweep {
namespace {

/// Does `key` (dotted) name a node of the resolved scenario?
bool names_a_key(const YAML::Node& root, const std::string& key) {
  YAML::Node node = YAML::Clone(root);
  std::stringstream parts(key);
  for (std::string part; std::getline(parts, part, '.');) {
    if (!node.IsMap()) return false;
    YAML::Node child = node[part];
    if (!child.IsDefined()) return false;
    node.reset(child);
  }
  return true;
}

std::string optional_field(const std::optional<double>& v) {
  return v ? format_number(*v) : std::string();
}

}  // namespace

BaseScenario BaseScenario::from(const io::ScenarioSource& source,
                                std::vector<std::string> overrides) {
  return BaseScenario{source.origin, source.default_name, source.text, std::move(overrides)};
}

bool SweepDefinition::has_random() const {
  for (const Param& p : params) {
    if (p.is_random()) return true;
  }
  return false;
}

SweepPlan::SweepPlan(SweepDefinition definition) : def_(std::move(definition)) {
  if (def_.params.empty()) {
    throw SweepError("a sweep needs at least one --param key.path=SPEC");
  }
  for (std::size_t i = 0; i < def_.params.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (def_.params[j].key == def_.params[i].key) {
        throw SweepError(fmt::format("--param {}: the key {} is already swept by --param {}",
                                     def_.params[i].argument(), def_.params[i].key,
                                     def_.params[j].argument()));
      }
    }
    (def_.params[i].is_random() ? random_ : grid_).push_back(i);
  }
  if (random_.empty() && def_.samples != 1) {
    throw SweepError(
        fmt::format("--samples {}: only with a random param (uniform:lo:hi, loguniform:lo:hi or "
                    "normal:mean:sd); a grid runs each point once",
                    def_.samples));
  }
  if (def_.samples < 1 || def_.samples > kMaxRuns) {
    throw SweepError(
        fmt::format("--samples {}: expected a whole number from 1 to {}", def_.samples, kMaxRuns));
  }
  std::uint64_t runs = 1;
  for (std::size_t i : grid_) {
    runs *= def_.params[i].values.size();
    if (runs > kMaxRuns) break;
  }
  grid_size_ = static_cast<std::size_t>(runs);
  if (runs <= kMaxRuns) runs *= def_.samples;
  if (runs > kMaxRuns) {
    throw SweepError(
        fmt::format("the sweep has more than {} runs (the product of the list and "
                    "range sizes, times --samples); split it into several sweeps",
                    kMaxRuns));
  }
  run_count_ = static_cast<std::size_t>(runs);

  // Throw as io::load_scenario(base text, base overrides) does, parsing the text once.
  variants_.emplace(def_.base.source(), def_.base.overrides);
  base_ = variants_->load({});
  const YAML::Node resolved = YAML::Load(io::scenario_to_yaml(base_));
  for (const Param& p : def_.params) check_key(p, resolved);

  // Every random value of the sweep, in run order, before any run starts.
  std::mt19937_64 rng(def_.seed);
  draws_.reserve(run_count_ * random_.size());
  for (std::size_t r = 0; r < run_count_; ++r) {
    for (std::size_t j : random_) draws_.push_back(draw(def_.params[j], rng));
  }
}

void SweepPlan::check_key(const Param& param, const YAML::Node& resolved) const {
  if (names_a_key(resolved, param.key)) return;
  // Not a key of the resolved scenario. The loader has the precise message (and accepts the
  // few keys that only a schedule written as a mapping has, such as references.z.initial).
  const std::string value = param.is_random() ? format_number(param.a) : param.values.front();
  const std::string assignment = param.key + "=" + value;
  std::vector<std::string> overrides = def_.base.overrides;
  overrides.push_back(assignment);
  try {
    io::load_scenario(def_.base.source(), overrides);
    return;
  } catch (const io::ScenarioError& e) {
    std::string why = e.what();
    const std::string prefix = "--set " + assignment + ": ";
    if (why.rfind(prefix, 0) == 0) why.erase(0, prefix.size());
    throw SweepError(fmt::format("--param {}: {}", param.argument(), why));
  }
}

std::vector<std::size_t> SweepPlan::runs() const {
  const Shard shard = def_.shard.value_or(Shard{});
  std::vector<std::size_t> runs;
  for (std::size_t r = shard.index; r < run_count_; r += shard.count) runs.push_back(r);
  return runs;
}

std::vector<std::string> SweepPlan::values(std::size_t run) const {
  if (run >= run_count_) throw std::out_of_range("sweep run index out of range");
  std::vector<std::string> values(def_.params.size());
  std::size_t point = run / static_cast<std::size_t>(def_.samples);
  // The last grid param varies fastest.
  for (auto it = grid_.rbegin(); it != grid_.rend(); ++it) {
    const std::vector<std::string>& v = def_.params[*it].values;
    values[*it] = v[point % v.size()];
    point /= v.size();
  }
  for (std::size_t j = 0; j < random_.size(); ++j) {
    values[random_[j]] = format_number(draws_[run * random_.size() + j]);
  }
  return values;
}

std::vector<std::string> SweepPlan::param_overrides(std::size_t run) const {
  const std::vector<std::string> v = values(run);
  std::vector<std::string> overrides;
  overrides.reserve(v.size());
  for (std::size_t i = 0; i < def_.params.size(); ++i) {
    overrides.push_back(def_.params[i].key + "=" + v[i]);
  }
  return overrides;
}

std::vector<std::string> SweepPlan::overrides(std::size_t run) const {
  std::vector<std::string> overrides = def_.base.overrides;
  for (std::string& o : param_overrides(run)) overrides.push_back(std::move(o));
  return overrides;
}

Scenario SweepPlan::scenario(std::size_t run) const { return variants_->load(param_overrides(run)); }

const char* status_name(RunStatus status) {
  switch (status) {
    case RunStatus::kOk:
      return status_name(EpisodeStatus::kOk);
    case RunStatus::kUnstable:
      return status_name(EpisodeStatus::kUnstable);
    case RunStatus::kNoContact:
      return status_name(EpisodeStatus::kNoContact);
    case RunStatus::kDiverged:
      return status_name(EpisodeStatus::kDiverged);
    case RunStatus::kDrifted:
      return status_name(EpisodeStatus::kDrifted);
    case RunStatus::kRejected:
      return "rejected";
  }
  return "?";
}

RunStatus run_status(EpisodeStatus status) {
  switch (status) {
    case EpisodeStatus::kOk:
      return RunStatus::kOk;
    case EpisodeStatus::kUnstable:
      return RunStatus::kUnstable;
    case EpisodeStatus::kNoContact:
      return RunStatus::kNoContact;
    case EpisodeStatus::kDiverged:
      return RunStatus::kDiverged;
    case EpisodeStatus::kDrifted:
      return RunStatus::kDrifted;
  }
  return RunStatus::kDiverged;
}

namespace {

/// A run ready to start: its scenario loaded and its simulator and controller built (the
/// factory's refusal rejects the run here).
struct PreparedRun {
  explicit PreparedRun(const Scenario& s)
      : simulator(s),
        controller(controller_registry().make(s)),
        law(controller_registry().compiled_law(s.controller_kind)) {}
  Simulator simulator;
  std::unique_ptr<Controller> controller;
  const CompiledLaw* law;  ///< the kind's compiled law, if it has one (it runs inline, in lanes)
};

/// Builds run `run`, or records in `out` why it is rejected.
std::unique_ptr<PreparedRun> prepare(const SweepPlan& plan, std::size_t run, RunOutcome& out) {
  out.run = run;
  try {
    return std::make_unique<PreparedRun>(plan.scenario(run));
  } catch (const io::ScenarioError& e) {
    out.status = RunStatus::kRejected;
    out.message = e.what();
  } catch (const std::invalid_argument& e) {  // a time plan the core refuses
    out.status = RunStatus::kRejected;
    out.message = e.what();
  }
  return nullptr;
}

/// A run's result into its outcome: the summary (up to a divergence), the status, and the
/// divergence's message.
void record(const BatchRunResult& result, RunOutcome& out) {
  out.summary = result.summary;
  out.status = run_status(result.summary.status);
  if (result.diverged) out.message = result.diverged->what();
}

/// Runs a prepared run by itself, its result into `out`.
void run_alone(PreparedRun& p, RunOutcome& out) {
  record(controller_registry().simulate(p.simulator, *p.controller, nullptr), out);
}

}  // namespace

std::optional<std::string> refused_runs(const SweepPlan& plan, std::span<const std::size_t> runs,
                                        unsigned threads) {
  struct Refusals {
    std::size_t count = 0;
    std::size_t first = 0;  ///< index into `runs` of the first refused run
    std::string message;
  };
  const std::size_t workers =
      std::max<std::size_t>(1, std::min<std::size_t>(threads, runs.size()));
  std::vector<Refusals> found(workers);
  std::atomic<std::size_t> next{0};
  const auto work = [&](Refusals& mine) {
    for (std::size_t i; (i = next.fetch_add(1)) < runs.size();) {
      std::string why;
      try {
        (void)plan.scenario(runs[i]);
        continue;
      } catch (const io::ScenarioError& e) {
        why = e.what();
      } catch (const std::invalid_argument& e) {
        why = e.what();
      }
      if (mine.count++ == 0 || i < mine.first) {
        mine.first = i;
        mine.message = std::move(why);
      }
    }
  };
  {
    std::vector<std::jthread> pool;
    for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work, std::ref(found[w]));
    work(found[0]);
  }
  Refusals all;
  for (Refusals& r : found) {
    if (r.count == 0) continue;
    if (all.count == 0 || r.first < all.first) {
      all.first = r.first;
      all.message = std::move(r.message);
    }
    all.count += r.count;
  }
  if (all.count == 0) return std::nullopt;
  const std::size_t run = runs[all.first];
  std::string values;
  const std::vector<std::string> v = plan.values(run);
  for (std::size_t i = 0; i < v.size(); ++i) {
    values += fmt::format("{}{}={}", i == 0 ? "" : ", ", plan.definition().params[i].key, v[i]);
  }
  return fmt::format("{} (run {}: {}; {} of the {} runs checked are refused)", all.message, run,
                     values, all.count, runs.size());
}

RunOutcome run_one(const SweepPlan& plan, std::size_t run) {
  RunOutcome out;
  if (const std::unique_ptr<PreparedRun> p = prepare(plan, run, out)) run_alone(*p, out);
  return out;
}

std::vector<RunOutcome> run_several(const SweepPlan& plan, std::span<const std::size_t> runs) {
  std::vector<RunOutcome> out(runs.size());
  std::vector<std::unique_ptr<PreparedRun>> prepared(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) prepared[i] = prepare(plan, runs[i], out[i]);

  // The first loaded run of a kind with a compiled law that lanes can run (a tool at the centre
  // of gravity: share_lanes with itself) and those that share lanes with it run in lanes; the
  // rest run alone.
  std::vector<std::size_t> lanes;
  std::vector<const Simulator*> sims;
  const CompiledLaw* law = nullptr;
  const ControllerRegistry& registry = controller_registry();
  for (std::size_t i = 0; i < runs.size() && lanes.size() < kLaneCount; ++i) {
    if (!prepared[i] || prepared[i]->law == nullptr) continue;
    const Simulator& sim = prepared[i]->simulator;
    if (registry.share_lanes(sims.empty() ? sim : *sims.front(), sim)) {
      lanes.push_back(i);
      sims.push_back(&prepared[i]->simulator);
      law = prepared[i]->law;
    }
  }
  if (!lanes.empty()) {
    const std::vector<BatchRunResult> results = law->simulate_lanes(sims);
    for (std::size_t j = 0; j < lanes.size(); ++j) {
      record(results[j], out[lanes[j]]);
      prepared[lanes[j]].reset();
    }
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (prepared[i]) run_alone(*prepared[i], out[i]);
  }
  return out;
}

SweepResults execute(const SweepPlan& plan, const ExecuteOptions& options) {
  const std::vector<std::size_t> all = plan.runs();
  const std::size_t skip = std::min(options.skip, all.size());
  const std::span<const std::size_t> runs = std::span<const std::size_t>(all).subspan(skip);
  const std::size_t total = runs.size();
  std::vector<std::unique_ptr<RunOutcome>> slots(total);  // 8 bytes per run until it is done
  const unsigned threads = static_cast<unsigned>(
      std::max<std::size_t>(1, std::min<std::size_t>(options.threads, total)));

  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::condition_variable changed;
  std::size_t done = 0;        // guarded by mutex
  unsigned running = threads;  // guarded by mutex
  std::exception_ptr failure;  // guarded by mutex

  const auto stopping = [&]() {
    return failed.load() || (options.stop != nullptr && options.stop->load());
  };
  // Each worker takes kLaneCount consecutive runs at a time and runs them as one batch.
  const auto worker = [&]() {
    while (!stopping()) {
      const std::size_t first = next.fetch_add(kLaneCount);
      if (first >= total) break;
      const std::size_t count = std::min<std::size_t>(kLaneCount, total - first);
      std::vector<std::unique_ptr<RunOutcome>> outcomes;
      try {
        for (RunOutcome& o : run_several(plan, runs.subspan(first, count))) {
          outcomes.push_back(std::make_unique<RunOutcome>(std::move(o)));
        }
      } catch (...) {  // not a run's outcome (out of memory, say): the sweep fails
        const std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
        failed = true;
      }
      const std::lock_guard<std::mutex> lock(mutex);
      for (std::size_t j = 0; j < outcomes.size(); ++j) {
        slots[first + j] = std::move(outcomes[j]);
      }
      done += count;
    }
    const std::lock_guard<std::mutex> lock(mutex);
    --running;
    changed.notify_all();
  };

  // The caller's callbacks run on this thread while the workers run: one that throws (a
  // journal that cannot be written, say) stops the sweep like a failed run, and is rethrown
  // once the workers have ended.
  const auto call = [&](std::unique_lock<std::mutex>& lock, const auto& callback) {
    lock.unlock();
    try {
      callback();
    } catch (...) {
      lock.lock();
      if (!failure) failure = std::current_exception();
      failed = true;
      return;
    }
    lock.lock();
  };
  // The finished runs before which every run is finished: handed to `finished` in order. A
  // filled slot is never touched by a worker again, so it is read here without the lock.
  std::size_t reported = 0;
  const auto report_finished = [&](std::unique_lock<std::mutex>& lock) {
    std::size_t ready = reported;
    while (ready < total && slots[ready]) ++ready;
    if (!options.finished || ready == reported || failure) {
      if (!options.finished) reported = ready;
      return;
    }
    call(lock, [&] {
      for (; reported < ready; ++reported) options.finished(*slots[reported]);
    });
  };

  std::vector<std::thread> pool;
  pool.reserve(threads);
  try {
    for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
  } catch (...) {  // no thread could be started: stop those that were, then fail
    failed = true;
    for (std::thread& t : pool) t.join();
    throw;
  }
  {
    // Woken when a worker ends; reports progress once per period, not once per run.
    std::unique_lock<std::mutex> lock(mutex);
    auto next_report = std::chrono::steady_clock::now() + options.progress_period;
    while (running > 0) {
      changed.wait_until(lock, next_report, [&] { return running == 0; });
      if (running == 0) break;
      next_report = std::chrono::steady_clock::now() + options.progress_period;
      report_finished(lock);
      if (options.progress && !failure) {
        const std::size_t now_done = done;
        call(lock, [&] { options.progress(skip + now_done, all.size()); });
      }
    }
  }
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  {
    std::unique_lock<std::mutex> lock(mutex);
    report_finished(lock);
  }
  if (failure) std::rethrow_exception(failure);
  if (options.progress) options.progress(skip + done, all.size());

  SweepResults results;
  results.skipped = skip;
  results.planned = all.size();
  for (std::unique_ptr<RunOutcome>& slot : slots) {
    if (!slot) break;  // the runs handed out are a prefix, and every one of them finished
    results.outcomes.push_back(std::move(*slot));
  }
  return results;
}

const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const MetricField& m : metric_fields()) out.emplace_back(m.name);
    return out;
  }();
  return names;
}

std::string csv_field(std::string_view text, bool always) {
  const bool quote =
      (always && !text.empty()) || text.find_first_of(",\"\r\n") != std::string::npos;
  if (!quote) return std::string(text);
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string results_csv_header(const SweepDefinition& definition) {
  std::string header = "run";
  for (const Param& p : definition.params) {
    header += ',';
    header += csv_field(p.key);
  }
  for (const std::string& m : metric_names()) {
    header += ',';
    header += m;
  }
  return header + ",status,message\n";
}

std::string results_row(const SweepPlan& plan, const RunOutcome& o) {
  const std::size_t metrics = metric_names().size();
  std::string row = fmt::format("{}", o.run);
  for (const std::string& v : plan.values(o.run)) {
    row += ',';
    row += csv_field(v);
  }
  if (o.status != RunStatus::kRejected) {
    for (const MetricField& m : metric_fields()) {
      row += ',';
      row += optional_field(m.value(o.summary));
    }
  } else {
    row += std::string(metrics, ',');
  }
  row += fmt::format(",{},{}\n", status_name(o.status), csv_field(o.message, true));
  return row;
}

std::string results_csv(const SweepPlan& plan, const std::vector<RunOutcome>& outcomes) {
  std::string csv = results_csv_header(plan.definition());
  for (const RunOutcome& o : outcomes) csv += results_row(plan, o);
  return csv;
}

std::vector<std::string_view> csv_records(std::string_view text) {
  std::vector<std::string_view> records;
  bool quoted = false;
  std::size_t start = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '"') quoted = !quoted;
    if (text[i] == '\n' && !quoted) {
      records.push_back(text.substr(start, i + 1 - start));
      start = i + 1;
    }
  }
  if (start < text.size()) records.push_back(text.substr(start));  // no final newline
  return records;
}

std::optional<std::size_t> run_of_record(std::string_view record) {
  const std::string_view field = record.substr(0, record.find(','));
  std::size_t run = 0;
  const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), run);
  if (ec != std::errc{} || ptr != field.data() + field.size() || field.empty()) return std::nullopt;
  return run;
}

std::optional<RunStatus> status_of_record(std::string_view record) {
  // The fields, split at the commas outside quotes; the status is the one before the message.
  std::vector<std::string_view> fields;
  bool quoted = false;
  std::size_t start = 0;
  for (std::size_t i = 0; i < record.size(); ++i) {
    if (record[i] == '"') quoted = !quoted;
    if (!quoted && (record[i] == ',' || record[i] == '\n')) {
      fields.push_back(record.substr(start, i - start));
      start = i + 1;
    }
  }
  if (fields.size() < 2) return std::nullopt;
  const std::string_view status = fields[fields.size() - 2];
  for (RunStatus s : {RunStatus::kOk, RunStatus::kUnstable, RunStatus::kNoContact,
                      RunStatus::kDiverged, RunStatus::kDrifted, RunStatus::kRejected}) {
    if (status == status_name(s)) return s;
  }
  return std::nullopt;
}

unsigned default_threads() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return static_cast<unsigned>(n);
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

}  // namespace quadforce::sweep
