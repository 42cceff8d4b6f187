// An arithmetic expression over named variables (the metrics of a run), for the objective and
// constraints of `quadforce tune`. Parsed by muParser, which stays out of this header.
#pragma once

#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace quadforce::tune {

/// A bad option of `quadforce tune`. what() is the whole user-facing message, naming it.
class TuneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The expression `text` over the variables `names`: numbers, + - * / ^, parentheses, and
/// muParser's functions (abs, min, max, sqrt, exp, log, sin, ...; `_pi`, `_e`). Comparisons
/// and the other operators of muParser are accepted as it defines them.
class Expression {
 public:
  /// Throws TuneError "OPTION: ..." (`option`, e.g. `--objective "a + b"`) for a syntax error
  /// or a name that is not one of `names`, with the position and the known names.
  Expression(std::string text, std::string option, std::span<const std::string_view> names);
  ~Expression();
  Expression(Expression&&) noexcept;
  Expression& operator=(Expression&&) noexcept;

  const std::string& text() const { return text_; }
  /// The names the expression uses, each once, in the order of `names`.
  const std::vector<std::string>& used() const { return used_; }
  /// The value, with `values[i]` the value of used()[i]. Not thread-safe (one parser).
  double evaluate(std::span<const double> values) const;

 private:
  struct Parser;
  std::string text_;
  std::vector<std::string> used_;
  std::unique_ptr<Parser> parser_;
};

}  // namespace quadforce::tune
