// An arithmetic expression over named variables (the metrics of a run), for the objective and
// constraints of `quadforce tune`. Parsed by muParser, which stays out of this header.
#pragma once

#include <cstddef>
#include <functional>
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

/// The longest expression accepted (characters).
inline constexpr std::size_t kMaxExpressionBytes = 1000;

/// The token-level whitelist an Expression's text passes before muParser sees it: numbers
/// (decimal, with an optional exponent), the names `names`, + - * / ^, comparisons (< <= > >=
/// == !=), && ||, parentheses, the functions abs sqrt exp log ln log2 log10 sign rint sin cos
/// tan asin acos atan sinh cosh tanh asinh acosh atanh (each followed by '('), min max sum avg
/// (the only place for a comma: between their arguments), the constants _pi and _e, spaces and
/// tabs. Calls `refuse(position, why)` (position from 0; it must throw) for the first other
/// token: an assignment (=, +=, ...), the comma operator, a control character or any other
/// byte, an unknown name, an unbalanced ')' or a text longer than kMaxExpressionBytes.
void check_tokens(std::string_view text, std::span<const std::string_view> names,
                  const std::function<void(std::size_t, const std::string&)>& refuse);

/// The expression `text` over the variables `names`: what check_tokens lets through, parsed
/// and evaluated by muParser.
class Expression {
 public:
  /// Throws TuneError "OPTION: ..." (`option`, e.g. `--objective "a + b"`) for a token that
  /// check_tokens refuses, a syntax error or a name that is not one of `names`, with the
  /// position (from 1) in the expression and the known names.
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
