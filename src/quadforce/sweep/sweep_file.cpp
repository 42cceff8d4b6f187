#include "quadforce/sweep/sweep_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <yaml-cpp/yaml.h>

#include <zlib.h>

#include <limits>
#include <set>
#include <sstream>

#include "quadforce/io/yaml_bounded.hpp"

namespace quadforce::sweep {
namespace {

constexpr int kVersion = 1;

std::string quoted(const std::string& s) {
  YAML::Emitter e;
  e << YAML::DoubleQuoted << s;
  return e.c_str();
}

std::string indented(const std::string& text, const std::string& indent) {
  std::string out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    out += line.empty() ? "\n" : indent + line + "\n";
  }
  return out;
}

/// `key: VALUE` where VALUE is `text` as a literal block scalar indented by indent + 2, so that
/// it reads back byte for byte (checked; else a double-quoted string).
std::string text_entry(const std::string& key, const std::string& text, const std::string& indent) {
  bool literal = !text.empty();
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\n' && c != '\t') || u == 0x7f) literal = false;
  }
  if (literal) {
    std::size_t trailing = 0;
    while (trailing < text.size() && text[text.size() - 1 - trailing] == '\n') ++trailing;
    const char* chomp = trailing == 0 ? "-" : (trailing == 1 ? "" : "+");
    std::string entry = indent + key + ": |2" + chomp + "\n";
    std::string body;
    std::size_t start = 0;
    const std::size_t content_end = text.size() - trailing;
    while (start < content_end) {
      std::size_t end = text.find('\n', start);
      if (end == std::string::npos || end > content_end) end = content_end;
      const std::string line = text.substr(start, end - start);
      body += line.empty() ? "\n" : indent + "  " + line + "\n";
      start = end + 1;
    }
    for (std::size_t i = 1; i < trailing; ++i) body += "\n";
    entry += body;
    try {
      const YAML::Node back = YAML::Load(entry);
      if (back[key].IsScalar() && back[key].Scalar() == text) return entry;
    } catch (const YAML::Exception&) {
    }
  }
  return indent + key + ": " + quoted(text) + "\n";
}

std::string definition_yaml(const SweepDefinition& d, const Scenario& base,
                            const ResultsRecord& results) {
  std::string y;
  y += "# quadforce sweep: every run of it is defined here. `quadforce sweep THIS_FILE` repeats\n"
       "# it (the same results.csv, byte for byte); see docs/sweeps.md.\n";
  y += fmt::format("sweep_version: {}\n", kVersion);
  y += "params:  # the first list or range varies slowest; run r = point r / samples, draw "
       "r % samples\n";
  for (const Param& p : d.params) {
    y += fmt::format("  - key: {}\n    spec: {}\n", quoted(p.key), quoted(p.spec));
  }
  y += fmt::format("samples: {}\n", d.samples);
  y += fmt::format("seed: {}\n", d.seed);
  y += fmt::format("shard: {}\n", d.shard ? quoted(d.shard->text()) : std::string("null"));
  y += "results:  # of the results file beside this one: every run in it or not, its rows after\n"
       "          # the header, the CRC-32 (zlib) of its bytes (to notice damage, not a signature)\n";
  y += fmt::format("  complete: {}\n  rows: {}\n  crc32: \"{:08x}\"\n",
                   results.complete ? "true" : "false", results.rows, results.crc32);
  y += "# The base scenario resolved, for reading (every key; checked against base below).\n";
  y += "scenario:\n" + indented(io::scenario_to_yaml(base), "  ");
  y += "# What each run loads: base.text, then base.overrides and the run's own values as --set.\n";
  y += "base:\n";
  y += "  origin: " + quoted(d.base.origin) + "\n";
  y += "  default_name: " + quoted(d.base.default_name) + "\n";
  if (d.base.overrides.empty()) {
    y += "  overrides: []\n";
  } else {
    y += "  overrides:\n";
    for (const std::string& o : d.base.overrides) y += "    - " + quoted(o) + "\n";
  }
  y += text_entry("text", d.base.text, "  ");
  return y;
}

/// Strict reading of one mapping of the sweep file.
class Reader {
 public:
  Reader(std::string origin, YAML::Node node, std::string path, std::vector<std::string> keys)
      : origin_(std::move(origin)),
        node_(std::move(node)),
        path_(std::move(path)),
        keys_(std::move(keys)) {
    if (!node_.IsMap()) fail(path_.empty() ? "(top level)" : path_, node_, "expected a mapping");
    std::set<std::string> seen;
    for (const auto& kv : node_) {
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) fail(join(key), kv.first, "duplicate key");
      bool known = false;
      for (const std::string& k : keys_) known = known || k == key;
      if (!known) {
        std::string names;
        for (const std::string& k : keys_) names += (names.empty() ? "" : ", ") + k;
        fail(join(key), kv.first,
             fmt::format("unknown key '{}'; the keys here are: {}", key, names));
      }
    }
  }

  std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  [[noreturn]] void fail(const std::string& path, const YAML::Node& node,
                         const std::string& message) const {
    if (node.IsDefined() && node.Mark().line >= 0) {
      throw SweepError(fmt::format("{}:{}: {}: {}", origin_, node.Mark().line + 1, path, message));
    }
    throw SweepError(fmt::format("{}: {}: {}", origin_, path, message));
  }

  bool has(const std::string& key) const { return node_[key].IsDefined(); }

  /// The key itself (for its line: a block mapping value starts on a later line).
  YAML::Node key_node(const std::string& key) const {
    for (const auto& kv : node_) {
      if (kv.first.Scalar() == key) return kv.first;
    }
    return node_;
  }

  YAML::Node required(const std::string& key) const {
    YAML::Node n = node_[key];
    if (!n.IsDefined()) fail(join(key), node_, "missing");
    return n;
  }

  std::string text(const std::string& key) const {
    YAML::Node n = required(key);
    if (!n.IsScalar()) fail(join(key), n, "expected a string");
    return n.Scalar();
  }

  std::uint64_t count(const std::string& key, std::uint64_t fallback, std::uint64_t min,
                      std::uint64_t max) const {
    if (!has(key)) return fallback;
    YAML::Node n = node_[key];
    if (!n.IsScalar())
      fail(join(key), n, fmt::format("expected a whole number from {} to {}", min, max));
    try {
      return parse_count(n.Scalar(), min, max, join(key));
    } catch (const SweepError& e) {
      fail(join(key), n, std::string(e.what()).substr(join(key).size() + 2));  // drop "key: "
    }
  }

  const std::string& origin() const { return origin_; }
  const YAML::Node& node() const { return node_; }

 private:
  std::string origin_;
  YAML::Node node_;
  std::string path_;
  std::vector<std::string> keys_;
};

}  // namespace

std::uint32_t crc32_of(std::string_view bytes, std::uint32_t crc) {
  return static_cast<std::uint32_t>(
      ::crc32_z(crc, reinterpret_cast<const Bytef*>(bytes.data()), bytes.size()));
}

void check_results_record(const std::optional<ResultsRecord>& record, std::string_view results_csv,
                          const std::string& dir, bool rows) {
  if (!record) {
    throw SweepError(fmt::format("{}/sweep.yaml: no results: record (of an older quadforce), so "
                                 "its results.csv cannot be checked; run the sweep (or the shard) again",
                                 dir));
  }
  if (crc32_of(results_csv) != record->crc32) {
    throw SweepError(fmt::format(
        "{0}/results.csv: does not match the CRC-32 recorded in {0}/sweep.yaml (the file was "
        "changed or damaged after the sweep wrote it); run the sweep (or the shard) again",
        dir));
  }
  // Rows after the header: its lines, less one (every line ends with a newline).
  const auto lines = static_cast<std::uint64_t>(
      std::count(results_csv.begin(), results_csv.end(), '\n'));
  if (rows && lines != record->rows + 1) {
    throw SweepError(fmt::format("{0}/results.csv: {1} rows, but {0}/sweep.yaml records {2}",
                                 dir, lines == 0 ? 0 : lines - 1, record->rows));
  }
}

std::string sweep_yaml(const SweepPlan& plan, const ResultsRecord& results) {
  return definition_yaml(plan.definition(), plan.base_scenario(), results);
}

std::string sweep_yaml(const SweepDefinition& definition, const Scenario& base,
                       const ResultsRecord& results) {
  return definition_yaml(definition, base, results);
}

bool is_sweep_file(const std::string& text) {
  try {
    const YAML::Node root = io::parse_yaml_bounded(text, "");
    return root.IsMap() && root["sweep_version"].IsDefined();
  } catch (const io::YamlInputError&) {
    return false;  // not read as a sweep file: the scenario loader says what is wrong with it
  }
}

SweepDefinition parse_sweep_yaml(const std::string& text, const std::string& origin) {
  return read_sweep_file(text, origin).definition;
}

SweepFile read_sweep_file(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = io::parse_yaml_bounded(text, origin);  // the scenario files' limits and messages
  } catch (const io::YamlInputError& e) {
    throw SweepError(e.what());
  }
  if (!root.IsDefined() || root.IsNull())
    throw SweepError(origin + ": empty; expected a sweep file");
  const Reader top(origin, root, "",
                   {"sweep_version", "params", "samples", "seed", "shard", "results", "scenario",
                    "base"});
  const YAML::Node version = top.required("sweep_version");
  if (!version.IsScalar() || version.Scalar() != std::to_string(kVersion)) {
    top.fail("sweep_version", version,
             fmt::format("expected {} (the version this quadforce reads), got '{}'", kVersion,
                         version.IsScalar() ? version.Scalar() : std::string("not a number")));
  }

  SweepDefinition d;
  const YAML::Node params = top.required("params");
  if (!params.IsSequence() || params.size() == 0) {
    top.fail("params", params, "expected a list of {key, spec}, at least one");
  }
  for (std::size_t i = 0; i < params.size(); ++i) {
    const Reader p(origin, params[i], fmt::format("params[{}]", i), {"key", "spec"});
    try {
      d.params.push_back(parse_param(p.text("key"), p.text("spec")));
    } catch (const SweepError& e) {
      if (std::string(e.what()).rfind(origin, 0) == 0) throw;
      p.fail(fmt::format("params[{}]", i), params[i], e.what());
    }
  }
  d.samples = top.count("samples", 1, 1, kMaxRuns);
  d.seed = top.count("seed", 0, 0, std::numeric_limits<std::uint64_t>::max());
  if (top.has("shard") && !root["shard"].IsNull()) {
    const YAML::Node shard = root["shard"];
    if (!shard.IsScalar()) top.fail("shard", shard, "expected null or \"i/N\"");
    try {
      d.shard = parse_shard(shard.Scalar(), "shard");
    } catch (const SweepError& e) {
      top.fail("shard", shard, std::string(e.what()).substr(7));  // drop the "shard: "
    }
  }

  std::optional<ResultsRecord> results;
  if (top.has("results")) {
    const Reader r(origin, root["results"], "results", {"complete", "rows", "crc32"});
    ResultsRecord record;
    const YAML::Node complete = r.required("complete");
    if (!complete.IsScalar() || (complete.Scalar() != "true" && complete.Scalar() != "false")) {
      r.fail("results.complete", complete, "expected true or false");
    }
    record.complete = complete.Scalar() == "true";
    r.required("rows");
    record.rows = r.count("rows", 0, 0, kMaxRuns);
    const std::string crc = r.text("crc32");
    if (crc.size() != 8 || crc.find_first_not_of("0123456789abcdef") != std::string::npos) {
      r.fail("results.crc32", root["results"]["crc32"],
             fmt::format("expected 8 hexadecimal digits (0-9, a-f), got '{}'", crc));
    }
    record.crc32 = static_cast<std::uint32_t>(std::stoul(crc, nullptr, 16));
    results = record;
  }

  const Reader base(origin, top.required("base"), "base",
                    {"origin", "default_name", "overrides", "text"});
  d.base.origin = base.text("origin");
  d.base.default_name = base.text("default_name");
  d.base.text = base.text("text");
  if (base.has("overrides")) {
    const YAML::Node overrides = base.node()["overrides"];
    if (!overrides.IsSequence())
      base.fail("base.overrides", overrides, "expected a list of key=value");
    for (std::size_t i = 0; i < overrides.size(); ++i) {
      if (!overrides[i].IsScalar()) {
        base.fail(fmt::format("base.overrides[{}]", i), overrides[i], "expected key=value");
      }
      d.base.overrides.push_back(overrides[i].Scalar());
    }
  }

  // The resolved scenario must be the one base gives: it is shown for reading, the runs load base.
  const Scenario resolved = io::load_scenario(d.base.source(), d.base.overrides);
  const YAML::Node shown = top.required("scenario");
  const std::string mismatch =
      "is not the scenario that base.text with base.overrides resolves to; the runs load base, "
      "so change a value there (or sweep a scenario file instead)";
  std::string shown_yaml;
  try {
    YAML::Emitter e;
    e << shown;
    shown_yaml = io::scenario_to_yaml(
        io::load_scenario({origin + " (scenario)", e.c_str(), d.base.default_name}));
  } catch (const io::ScenarioError& e) {
    top.fail("scenario", top.key_node("scenario"), mismatch + " (" + e.what() + ")");
  }
  if (shown_yaml != io::scenario_to_yaml(resolved))
    top.fail("scenario", top.key_node("scenario"), mismatch);
  return SweepFile{std::move(d), resolved, results};
}

}  // namespace quadforce::sweep
