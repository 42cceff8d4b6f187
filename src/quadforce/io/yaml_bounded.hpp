// YAML text parsed within the input limits (input_limits.hpp): one reader for every YAML that
// quadforce takes in (scenario files, --set values, sweep files), so that they share the same
// bounds and the same messages.
#pragma once

#include <yaml-cpp/yaml.h>

#include <optional>
#include <stdexcept>
#include <string>

namespace quadforce::io {

/// A YAML text that is malformed or outside the limits. what() is the whole message,
/// "ORIGIN:LINE: DETAIL" (or "ORIGIN: DETAIL" when no line applies).
class YamlInputError : public std::runtime_error {
 public:
  YamlInputError(const std::string& origin, std::optional<int> line, const std::string& detail);
  /// The message without its "ORIGIN:LINE: " prefix.
  const std::string& detail() const { return detail_; }
  std::optional<int> line() const { return line_; }

 private:
  std::optional<int> line_;
  std::string detail_;
};

/// The document of `text` (a Null node for a text without one), checked before its tree is
/// built: at most kMaxYamlFileBytes long, nesting at most kMaxYamlDepth deep, at most
/// kMaxYamlNodes nodes (aliases counted as the nodes they repeat), and one document only (a
/// second one, after "---" or "...", is an error naming its line). Throws YamlInputError, whose
/// message starts with `origin` and the line (from 1); malformed YAML gives
/// "ORIGIN:LINE: malformed YAML: yaml-cpp's reason".
YAML::Node parse_yaml_bounded(const std::string& text, const std::string& origin);

}  // namespace quadforce::io
