// tune's expressions on arbitrary text: `--objective EXPR` (tune::Expression over the metric
// names) and `--constraint "EXPR <= N"` (tune::parse_constraint, then its expression) throw
// tune::TuneError or give what docs/tuning.md promises: an expression of numbers, metric names,
// + - * / ^, comparisons, && ||, parentheses and the allowed functions only (no assignment, no
// comma operator, no control character), that uses only metric names and evaluates to a double
// or a TuneError for any values of them.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "quadforce/tune/expression.hpp"
#include "quadforce/tune/metric_value.hpp"
#include "quadforce/tune/tune.hpp"

using quadforce::fuzz::check;
using quadforce::fuzz::expect_only;
using quadforce::tune::TuneError;

namespace {

/// What the whitelist promises of an accepted text, checked byte by byte independently of it:
/// every '=' belongs to <=, >=, == or !=; no control character but a tab; no byte above ASCII.
void check_accepted_text(const std::string& text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    check(c == '\t' || (c >= 0x20 && c < 0x7f), "an accepted expression holds a control or non-ASCII byte: " + text);
    if (c != '=') continue;
    const bool compared = (i > 0 && (text[i - 1] == '<' || text[i - 1] == '>' || text[i - 1] == '=' ||
                                     text[i - 1] == '!')) ||
                          (i + 1 < text.size() && text[i + 1] == '=');
    check(compared, "an accepted expression holds an assignment: " + text);
  }
}

void evaluate_everywhere(const quadforce::tune::Expression& e) {
  const std::span<const std::string_view> names = quadforce::tune::metric_names();
  for (const std::string& used : e.used()) {
    check(std::find(names.begin(), names.end(), used) != names.end(),
          "an expression uses a name that is no metric: " + used);
  }
  for (const double x : {0.0, 1.0, -2.5, 1e308, std::numeric_limits<double>::quiet_NaN()}) {
    const std::vector<double> values(e.used().size(), x);
    expect_only<TuneError>("Expression::evaluate", [&] { (void)e.evaluate(values); });
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = quadforce::fuzz::text_of(data, size);
  const std::span<const std::string_view> names = quadforce::tune::metric_names();

  expect_only<TuneError>("Expression", [&] {
    const quadforce::tune::Expression e(text, "--objective", names);
    check(e.text() == text, "Expression does not keep its text");
    check_accepted_text(text);
    evaluate_everywhere(e);
  });
  expect_only<TuneError>("parse_constraint", [&] {
    const quadforce::tune::ConstraintText c = quadforce::tune::parse_constraint(text);
    check(std::isfinite(c.bound), "a constraint's bound is not finite: " + text);
    const quadforce::tune::Expression e(c.expression, "--constraint", names);
    check_accepted_text(c.expression);
    evaluate_everywhere(e);
  });
  return 0;
}
