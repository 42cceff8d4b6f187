#include "quadforce/io/yaml_bounded.hpp"

#include <fmt/format.h>
#include <yaml-cpp/eventhandler.h>

#include <cstdint>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

#include "quadforce/io/input_limits.hpp"

namespace quadforce::io {

YamlInputError::YamlInputError(const std::string& origin, std::optional<int> line,
                               const std::string& detail)
    : std::runtime_error(line ? fmt::format("{}:{}: {}", origin, *line, detail)
                              : fmt::format("{}: {}", origin, detail)),
      line_(line),
      detail_(detail) {}

namespace {

/// Counts the parser's events before any tree exists: depth, nodes and documents. It throws as
/// soon as a limit is passed, so that neither yaml-cpp's recursion nor its tree ever grows past
/// them.
class LimitChecker final : public YAML::EventHandler {
 public:
  explicit LimitChecker(const std::string& origin) : origin_(origin) {}

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ > 1) {
      fail(mark, "a second YAML document (after '---' or '...'); the text must hold one "
                 "document only");
    }
  }
  void OnDocumentEnd() override {}

  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { leaf(mark, anchor); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const auto it = anchored_size_.find(anchor);
    add(mark, it == anchored_size_.end() ? 1 : it->second);
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                const std::string&) override {
    leaf(mark, anchor);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& detail) const {
    throw YamlInputError(origin_, mark.line >= 0 ? std::optional<int>(mark.line + 1) : std::nullopt,
                         detail);
  }

  void add(const YAML::Mark& mark, std::uint64_t count) {
    nodes_ += count;
    if (nodes_ > kMaxYamlNodes) {
      fail(mark, fmt::format("more than {} YAML nodes (keys, values and list items, an alias "
                             "counted as what it repeats); see the limits in "
                             "docs/scenario-format.md",
                             kMaxYamlNodes));
    }
  }
  void leaf(const YAML::Mark& mark, YAML::anchor_t anchor) {
    add(mark, 1);
    if (anchor != YAML::NullAnchor) anchored_size_[anchor] = 1;
  }
  void open(const YAML::Mark& mark, YAML::anchor_t anchor) {
    add(mark, 1);
    if (static_cast<int>(open_.size()) >= kMaxYamlDepth) {
      fail(mark, fmt::format("mappings and lists nested more than {} levels deep; see the "
                             "limits in docs/scenario-format.md",
                             kMaxYamlDepth));
    }
    open_.push_back({anchor, nodes_ - 1});
  }
  void close() {
    const auto [anchor, nodes_before] = open_.back();
    open_.pop_back();
    if (anchor != YAML::NullAnchor) anchored_size_[anchor] = nodes_ - nodes_before;
  }

  const std::string& origin_;
  int documents_ = 0;
  std::uint64_t nodes_ = 0;
  std::vector<std::pair<YAML::anchor_t, std::uint64_t>> open_;  // collections being read
  std::map<YAML::anchor_t, std::uint64_t> anchored_size_;       // nodes under each anchor
};

}  // namespace

YAML::Node parse_yaml_bounded(const std::string& text, const std::string& origin) {
  if (text.size() > kMaxYamlFileBytes) {
    throw YamlInputError(origin, std::nullopt,
                         fmt::format("{} bytes of YAML, more than the limit of {} bytes; see the "
                                     "limits in docs/scenario-format.md",
                                     text.size(), kMaxYamlFileBytes));
  }
  try {
    // First the events alone: they stop at the first limit passed, before any tree is built.
    std::istringstream events_in(text);
    YAML::Parser parser(events_in);
    LimitChecker checker(origin);
    while (parser.HandleNextDocument(checker)) {
    }
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    // Includes yaml-cpp's DeepRecursion, which the depth limit keeps out of reach.
    const std::optional<int> line =
        e.mark.line >= 0 ? std::optional<int>(e.mark.line + 1) : std::nullopt;
    throw YamlInputError(origin, line, "malformed YAML: " + e.msg);
  }
}

}  // namespace quadforce::io
