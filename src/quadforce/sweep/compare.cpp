#include "quadforce/sweep/compare.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <sstream>
#include <vector>

#include "quadforce/io/scenario_yaml.hpp"

namespace quadforce::sweep {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::size_t indent_of(const std::string& line) {
  const std::size_t i = line.find_first_not_of(' ');
  return i == std::string::npos ? line.size() : i;
}

/// Line `at` of a YAML text written as io::scenario_to_yaml writes (two-space block mappings)
/// as "dotted.key: value", its sections found by indentation; comments left out.
std::string keyed_line(const std::vector<std::string>& lines, std::size_t at) {
  if (at >= lines.size()) return "(nothing)";
  std::vector<std::pair<std::size_t, std::string>> sections;
  for (std::size_t i = 0; i <= at; ++i) {
    const std::string& line = lines[i];
    const std::size_t indent = indent_of(line);
    if (indent == line.size() || line[indent] == '#') continue;
    while (!sections.empty() && sections.back().first >= indent) sections.pop_back();
    if (i == at) break;
    const std::size_t colon = line.find(':', indent);
    if (colon != std::string::npos && line[indent] != '-') {
      std::string rest = line.substr(colon + 1);
      const std::size_t comment = rest.find('#');
      if (comment != std::string::npos) rest.erase(comment);
      if (rest.find_first_not_of(' ') == std::string::npos) {
        sections.emplace_back(indent, line.substr(indent, colon - indent));
      }
    }
  }
  std::string text = lines[at].substr(indent_of(lines[at]));
  const std::size_t comment = text.find("  #");
  if (comment != std::string::npos) text.erase(comment);
  std::string path;
  for (const auto& section : sections) {
    path += section.second;
    path += '.';
  }
  return path + text;
}

/// The first line where two texts differ (0-based), or nullopt when they are equal.
std::optional<std::size_t> first_difference(const std::vector<std::string>& a,
                                            const std::vector<std::string>& b) {
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    if (i >= a.size() || i >= b.size() || a[i] != b[i]) return i;
  }
  return std::nullopt;
}

/// A YAML value in one canonical spelling: numbers in their shortest exact form (as the loader
/// reads them, yaml-cpp's way), everything else as written; sequences and mappings in flow form.
std::string canonical(const YAML::Node& node) {
  if (node.IsScalar()) {
    if (const std::optional<double> x = io::yaml_number(node.Scalar())) return format_number(*x);
    std::string s = "'";
    s += node.Scalar();
    s += '\'';
    return s;
  }
  if (node.IsSequence()) {
    std::string s = "[";
    for (std::size_t i = 0; i < node.size(); ++i) {
      if (i > 0) s += ',';
      s += canonical(node[i]);
    }
    return s + "]";
  }
  if (node.IsMap()) {
    std::string s = "{";
    bool first = true;
    for (const auto& kv : node) {
      if (!first) s += ',';
      s += kv.first.Scalar();
      s += ':';
      s += canonical(kv.second);
      first = false;
    }
    return s + "}";
  }
  return "~";
}

/// An override "key=value" with its value in canonical spelling (as written if it does not
/// parse: the loader then refuses it, and two such overrides are the same only as written).
std::string canonical_override(const std::string& override_text) {
  const std::size_t eq = override_text.find('=');
  if (eq == std::string::npos) return override_text;
  try {
    return override_text.substr(0, eq) + "=" + canonical(YAML::Load(override_text.substr(eq + 1)));
  } catch (const YAML::Exception&) {
    return override_text;
  }
}

bool same_param(const Param& a, const Param& b) {
  if (a.key != b.key || a.is_random() != b.is_random()) return false;
  if (a.is_random()) return a.kind == b.kind && a.a == b.a && a.b == b.b;
  return a.values == b.values;
}

std::string params_text(const std::vector<Param>& params) {
  std::string s;
  for (const Param& p : params) {
    s += s.empty() ? "--param " : " --param ";
    s += p.argument();
  }
  return s;
}

std::string shard_text(const SweepDefinition& d) { return d.shard ? d.shard->text() : "none"; }

}  // namespace

std::string sweep_difference(const SweepDefinition& a, const Scenario& a_base,
                             const SweepDefinition& b, const Scenario& b_base, ShardMatch shard) {
  bool same_params = a.params.size() == b.params.size();
  for (std::size_t i = 0; same_params && i < a.params.size(); ++i) {
    same_params = same_param(a.params[i], b.params[i]);
  }
  if (!same_params) {
    return fmt::format("params {} instead of {}", params_text(b.params), params_text(a.params));
  }
  if (a.samples != b.samples) return fmt::format("samples {} instead of {}", b.samples, a.samples);
  if (a.seed != b.seed) return fmt::format("seed {} instead of {}", b.seed, a.seed);
  const std::size_t a_count = a.shard ? a.shard->count : 1;
  const std::size_t b_count = b.shard ? b.shard->count : 1;
  if (shard == ShardMatch::kCountAndIndex && a.shard != b.shard) {
    return fmt::format("shard {} instead of {}", shard_text(b), shard_text(a));
  }
  if (a_count != b_count) return fmt::format("{} shards instead of {}", b_count, a_count);

  const std::vector<std::string> ra = lines_of(io::scenario_to_yaml(a_base));
  const std::vector<std::string> rb = lines_of(io::scenario_to_yaml(b_base));
  if (const std::optional<std::size_t> at = first_difference(ra, rb)) {
    return fmt::format("the base scenario resolves to {} instead of {}", keyed_line(rb, *at),
                       keyed_line(ra, *at));
  }
  const std::vector<std::string> ta = lines_of(a.base.text);
  const std::vector<std::string> tb = lines_of(b.base.text);
  if (a.base.text != b.base.text) {
    const std::size_t at = first_difference(ta, tb).value_or(std::min(ta.size(), tb.size()));
    return fmt::format(
        "the base scenario's text differs at line {} (of {} and {}): it resolves to the same "
        "scenario, but the runs may not (a default such as output.dt or assumed_ceiling that "
        "follows a swept key in one text can be written out in the other)",
        at + 1, b.base.origin, a.base.origin);
  }
  std::vector<std::string> oa;
  std::vector<std::string> ob;
  for (const std::string& o : a.base.overrides) oa.push_back(canonical_override(o));
  for (const std::string& o : b.base.overrides) ob.push_back(canonical_override(o));
  if (oa != ob) {
    const auto list = [](const std::vector<std::string>& overrides) {
      std::string s;
      for (const std::string& o : overrides) {
        s += s.empty() ? "--set " : " --set ";
        s += o;
      }
      return s.empty() ? std::string("none") : s;
    };
    return fmt::format("other base overrides: {} instead of {}", list(b.base.overrides),
                       list(a.base.overrides));
  }
  return {};
}

}  // namespace quadforce::sweep
