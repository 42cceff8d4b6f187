#include "quadforce/tune/expression.hpp"

#include <fmt/format.h>
#include <muParser.h>

#include <algorithm>
#include <map>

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

}  // namespace

Expression::Expression(std::string text, std::string option,
                       std::span<const std::string_view> names)
    : text_(std::move(text)), parser_(std::make_unique<Parser>()) {
  const auto fail = [&](const std::string& why) -> TuneError {
    return TuneError(fmt::format("{}: {}", option, why));
  };
  if (text_.find_first_not_of(" \t") == std::string::npos) throw fail("the expression is empty");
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
    throw fail(fmt::format("{} (at character {} of \"{}\")", e.GetMsg(), e.GetPos() + 1, text_));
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
