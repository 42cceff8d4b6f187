#include "quadforce/tune/expression.hpp"

#include <fmt/format.h>
#include <muParser.h>

#include <algorithm>
#include <cctype>
#include <iterator>
#include <map>
#include <stdexcept>

#include "quadforce/io/input_limits.hpp"

namespace quadforce::tune {

struct Expression::Parser {
  mu::Parser parser;
  /// One slot per used name; muParser reads the variables through pointers to them.
  std::vector<double> slots;
};

namespace {

std::string joined(std::span<const std::string_view> names) {
  std::string out;
  for (std::string_view n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

/// muParser's functions that an expression may call: those of one argument, and those of
/// several (the only place a comma is allowed is between their arguments).
constexpr std::string_view kFunctions[] = {
    "abs",  "sqrt", "exp",  "log",   "ln",    "log2",  "log10", "sign",  "rint",
    "sin",  "cos",  "tan",  "asin",  "acos",  "atan",  "sinh",  "cosh",  "tanh",
    "asinh", "acosh", "atanh"};
constexpr std::string_view kListFunctions[] = {"min", "max", "sum", "avg"};
constexpr std::string_view kConstants[] = {"_pi", "_e"};

template <std::size_t N>
bool among(const std::string_view (&list)[N], std::string_view name) {
  return std::find(std::begin(list), std::end(list), name) != std::end(list);
}

bool name_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0 || c == '_'; }
bool name_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; }
bool digit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

void check_tokens(std::string_view text, std::span<const std::string_view> names,
                  const std::function<void(std::size_t, const std::string&)>& refuse_with) {
  const auto refuse = [&](std::size_t at, const std::string& why) {
    refuse_with(at, why);
    throw std::logic_error("check_tokens: refuse() returned");  // it must throw
  };
  if (text.size() > kMaxExpressionBytes) {
    refuse(kMaxExpressionBytes, fmt::format("the expression is longer than {} characters",
                                            kMaxExpressionBytes));
  }
  // One entry per open parenthesis: whether it opens the arguments of a function of several.
  std::vector<bool> open;
  const std::string allowed =
      "an expression holds numbers, metric names, + - * / ^, comparisons (< <= > >= == !=), "
      "&& ||, parentheses and the functions " +
      [] {
        std::string f;
        for (std::string_view n : kFunctions) f += std::string(n) + ", ";
        for (std::string_view n : kListFunctions) f += std::string(n) + ", ";
        return f + "_pi, _e";
      }();
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    const auto two = [&](const char* op) { return text.substr(i, 2) == op; };
    if (c == ' ' || c == '\t') {
      ++i;
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      refuse(i, fmt::format("control character 0x{:02x}; {}", static_cast<unsigned char>(c),
                            allowed));
    } else if (static_cast<unsigned char>(c) >= 0x80) {
      refuse(i, fmt::format("byte 0x{:02x} (not ASCII); {}", static_cast<unsigned char>(c),
                            allowed));
    } else if (digit(c) || (c == '.' && i + 1 < text.size() && digit(text[i + 1]))) {
      while (i < text.size() && digit(text[i])) ++i;
      if (i < text.size() && text[i] == '.') ++i;
      while (i < text.size() && digit(text[i])) ++i;
      if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
        std::size_t j = i + 1;
        if (j < text.size() && (text[j] == '+' || text[j] == '-')) ++j;
        if (j < text.size() && digit(text[j])) {
          while (j < text.size() && digit(text[j])) ++j;
          i = j;
        }
      }
    } else if (name_start(c)) {
      const std::size_t begin = i;
      while (i < text.size() && name_char(text[i])) ++i;
      const std::string_view name = text.substr(begin, i - begin);
      std::size_t next = i;
      while (next < text.size() && (text[next] == ' ' || text[next] == '\t')) ++next;
      const bool called = next < text.size() && text[next] == '(';
      if (among(kFunctions, name) || among(kListFunctions, name)) {
        if (!called) refuse(begin, fmt::format("the function '{}' without '(' after it", name));
        open.push_back(among(kListFunctions, name));
        i = next + 1;
      } else if (among(kConstants, name) ||
                 std::find(names.begin(), names.end(), name) != names.end()) {
        if (called) refuse(next, fmt::format("'(' after '{}', which is not a function", name));
      } else {
        refuse(begin, fmt::format("unknown name '{}'; the metrics are: {}", name, joined(names)));
      }
    } else if (two("<=") || two(">=") || two("==") || two("!=") || two("&&") || two("||")) {
      i += 2;
    } else if (c == '+' || c == '-' || c == '*' || c == '/' || c == '^') {
      if (i + 1 < text.size() && text[i + 1] == '=') {
        refuse(i, fmt::format("assignment '{}='; {}", c, allowed));
      }
      ++i;
    } else if (c == '<' || c == '>') {
      ++i;
    } else if (c == '(') {
      open.push_back(false);
      ++i;
    } else if (c == ')') {
      if (open.empty()) refuse(i, "')' without a '(' before it");
      open.pop_back();
      ++i;
    } else if (c == ',') {
      if (open.empty() || !open.back()) {
        refuse(i, "the comma operator ','; a comma only separates the arguments of min, max, "
                  "sum and avg");
      }
      ++i;
    } else if (c == '=') {
      refuse(i, fmt::format("assignment '='; compare with '==' (or write a constraint as "
                            "EXPR <= NUMBER); {}", allowed));
    } else {
      refuse(i, fmt::format("the character '{}'; {}", c, allowed));
    }
  }
}

Expression::Expression(std::string text, std::string option,
                       std::span<const std::string_view> names)
    : text_(std::move(text)), parser_(std::make_unique<Parser>()) {
  const auto fail = [&](const std::string& why) -> TuneError {
    return TuneError(fmt::format("{}: {}", option, why));
  };
  if (text_.find_first_not_of(" \t") == std::string::npos) throw fail("the expression is empty");
  // Only the tokens of an arithmetic expression over the metrics reach muParser: its
  // assignment and comma operator would make an expression (a constraint) a constant.
  check_tokens(text_, names, [&](std::size_t at, const std::string& why) {
    throw fail(
        fmt::format("{} (at character {} of \"{}\")", why, at + 1, io::echoed_option(text_)));
  });
  mu::Parser& p = parser_->parser;
  try {
    p.SetExpr(text_);
    // Every name the text uses, defined or not (muParser collects undefined ones here).
    const mu::varmap_type used = p.GetUsedVar();
    for (const auto& [name, ignored] : used) {
      if (std::find(names.begin(), names.end(), name) == names.end()) {
        throw fail(fmt::format("unknown name '{}'; the metrics are: {}", name, joined(names)));
      }
    }
    for (std::string_view n : names) {
      if (used.count(std::string(n)) > 0) used_.emplace_back(n);
    }
    // Pointers into `slots` must not move: sized once, here.
    parser_->slots.assign(used_.size(), 1.0);
    for (std::size_t i = 0; i < used_.size(); ++i) p.DefineVar(used_[i], &parser_->slots[i]);
    p.Eval();  // the whole syntax is checked by the first evaluation
  } catch (const mu::ParserError& e) {
    throw fail(fmt::format("{} (at character {} of \"{}\")", e.GetMsg(), e.GetPos() + 1,
                           io::echoed_option(text_)));
  }
}

Expression::~Expression() = default;
Expression::Expression(Expression&&) noexcept = default;
Expression& Expression::operator=(Expression&&) noexcept = default;

double Expression::evaluate(std::span<const double> values) const {
  std::copy(values.begin(), values.end(), parser_->slots.begin());
  try {
    return parser_->parser.Eval();
  } catch (const mu::ParserError& e) {
    throw TuneError(fmt::format("evaluating \"{}\": {}", text_, e.GetMsg()));
  }
}

}  // namespace quadforce::tune
