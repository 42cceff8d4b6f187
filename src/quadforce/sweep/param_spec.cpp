#include "quadforce/sweep/param_spec.hpp"

#include <fmt/format.h>

#include "quadforce/io/input_limits.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>

namespace quadforce::sweep {
namespace {

constexpr const char* kForms =
    "expected a list a,b,c, a range start:stop:count or start:stop:count:log, uniform:lo:hi, "
    "loguniform:lo:hi or normal:mean:sd";

/// The most points one range may have (the whole sweep has its own limit).
constexpr std::uint64_t kMaxCount = 10'000'000;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

/// Splits at `sep` outside brackets ([], {}) and quotes, so that a list item may be a flow
/// list or mapping ("[0.01,0,0],[0.02,0,0]").
std::vector<std::string_view> split_top(std::string_view text, char sep) {
  std::vector<std::string_view> parts;
  int depth = 0;
  char quote = 0;
  std::size_t start = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    } else if (c == sep && depth == 0) {
      parts.push_back(text.substr(start, i - start));
      start = i + 1;
    }
  }
  parts.push_back(text.substr(start));
  return parts;
}

/// A decimal number as written: (-1)^negative * digits * 10^exponent, digits without leading
/// zeros ("0" for zero).
struct Decimal {
  bool negative = false;
  std::string digits;
  long exponent = 0;
};

std::optional<Decimal> parse_decimal(std::string_view s) {
  Decimal d;
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) d.negative = s[i++] == '-';
  std::string digits;
  long exponent = 0;
  bool any = false;
  for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i, any = true) digits += s[i];
  if (i < s.size() && s[i] == '.') {
    for (++i; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i, any = true) {
      digits += s[i];
      --exponent;
    }
  }
  if (!any) return std::nullopt;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    bool negative_exponent = false;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) negative_exponent = s[i++] == '-';
    long e = 0;
    bool any_exponent = false;
    for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i, any_exponent = true) {
      if (e > 100000) return std::nullopt;
      e = e * 10 + (s[i] - '0');
    }
    if (!any_exponent) return std::nullopt;
    exponent += negative_exponent ? -e : e;
  }
  if (i != s.size()) return std::nullopt;
  const std::size_t first = digits.find_first_not_of('0');
  if (first == std::string::npos) {
    d.digits.assign(1, '0');
    d.exponent = 0;
    return d;
  }
  digits.erase(0, first);
  // Trailing zeros go into the exponent: 5000 = 5e3.
  while (digits.size() > 1 && digits.back() == '0') {
    digits.pop_back();
    ++exponent;
  }
  d.digits = std::move(digits);
  d.exponent = exponent;
  return d;
}

double decimal_to_double(const std::string& mantissa_text) {
  double value = 0.0;
  const char* end = mantissa_text.data() + mantissa_text.size();
  const auto [ptr, ec] = std::from_chars(mantissa_text.data(), end, value);
  // Out of range gives ec = result_out_of_range; callers check finiteness themselves.
  if (ec == std::errc::result_out_of_range) {
    return mantissa_text.find("e-") != std::string::npos ? 0.0
                                                         : std::numeric_limits<double>::infinity();
  }
  (void)ptr;
  return value;
}

std::string decimal_text(const Decimal& d, long extra_exponent = 0) {
  return fmt::format("{}{}e{}", d.negative ? "-" : "", d.digits, d.exponent + extra_exponent);
}

__extension__ typedef __int128 Int128;
__extension__ typedef unsigned __int128 UInt128;

std::string to_string(UInt128 u) {
  if (u == 0) return "0";
  std::string s;
  while (u != 0) {
    s += static_cast<char>('0' + static_cast<int>(u % 10));
    u /= 10;
  }
  std::reverse(s.begin(), s.end());
  return s;
}

/// digits * 10^shift as an integer, if it stays below 10^22.
std::optional<Int128> scaled(const Decimal& d, long shift) {
  if (static_cast<long>(d.digits.size()) + shift > 22) return std::nullopt;
  Int128 v = 0;
  for (char c : d.digits) v = v * 10 + (c - '0');
  for (long k = 0; k < shift; ++k) v *= 10;
  return d.negative ? -v : v;
}

/// Interior points of a linear range from the decimals as written: the double nearest to
/// (start (n-1-i) + stop i) / (n-1) computed exactly, so that 0.5:1.5:11 gives 0.6, 0.7, ...
/// Nullopt when the numbers have too many digits for this (then doubles are used).
std::optional<std::vector<double>> exact_linear(const Decimal& start, const Decimal& stop,
                                                std::uint64_t count) {
  const long e = std::min(start.exponent, stop.exponent);
  const std::optional<Int128> a = scaled(start, start.exponent - e);
  const std::optional<Int128> b = scaled(stop, stop.exponent - e);
  if (!a || !b) return std::nullopt;
  const auto n1 = static_cast<Int128>(count - 1);
  std::vector<double> values;
  for (std::uint64_t i = 1; i + 1 < count; ++i) {
    const auto k = static_cast<Int128>(i);
    const Int128 numerator = *a * (n1 - k) + *b * k;
    const bool negative = numerator < 0;
    const auto u = static_cast<UInt128>(negative ? -numerator : numerator);
    const auto d = static_cast<UInt128>(n1);
    std::string text = negative ? "-" : "";
    text += to_string(u / d);
    UInt128 r = u % d;
    text += '.';
    for (int digit = 0; digit < 60; ++digit) {
      r *= 10;
      text += static_cast<char>('0' + static_cast<int>(r / d));
      r %= d;
    }
    if (r != 0) text += '1';  // sticky: below the 60th digit the value is not a round number
    text += fmt::format("e{}", e);
    values.push_back(decimal_to_double(text));
  }
  return values;
}

class SpecParser {
 public:
  SpecParser(const std::string& key, const std::string& spec) {
    param_.key = key;
    param_.spec = spec;
  }

  Param parse() {
    const std::string_view spec = trim(param_.spec);
    if (spec.empty()) fail(std::string("empty SPEC; ") + kForms);
    const std::vector<std::string_view> fields = split_top(spec, ':');
    if (fields.size() == 1) {
      parse_list(spec);
    } else {
      const std::string_view head = trim(fields[0]);
      if (head == "uniform" || head == "loguniform" || head == "normal") {
        parse_random(head, fields);
      } else if (!head.empty() && std::all_of(head.begin(), head.end(), [](char c) {
                   return std::isalpha(static_cast<unsigned char>(c)) != 0 || c == '_';
                 })) {
        fail(fmt::format("unknown kind '{}'; {}", io::echoed(head), kForms));
      } else {
        parse_range(fields);
      }
    }
    return param_;
  }

 private:
  [[noreturn]] void fail(const std::string& message) const {
    // Every value quoted is bounded (io::echoed): a SPEC may be megabytes long.
    throw SweepError(fmt::format("--param {}: {}", io::echoed_option(param_.argument()), message));
  }

  double number(std::string_view field, const char* name, const char* form) const {
    const std::string_view t = trim(field);
    const std::optional<double> v = parse_number(t);
    if (!v) {
      fail(fmt::format("{}: expected a finite number in {}, got '{}'", name, form, io::echoed(t)));
    }
    return *v;
  }

  void parse_list(std::string_view spec) {
    param_.kind = ParamKind::kList;
    const std::vector<std::string_view> items = split_top(spec, ',');
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string_view item = trim(items[i]);
      if (item.empty()) {
        fail(
            fmt::format("item {} of {} in the list is empty; expected a,b,c with a value in "
                        "every place",
                        i + 1, items.size()));
      }
      // Numbers are rewritten in their shortest exact form; anything else (a word, null, a
      // flow list) is passed on as written and validated like --set.
      const std::optional<double> v = parse_number(item);
      param_.values.push_back(v ? format_number(*v) : std::string(item));
    }
  }

  void parse_range(const std::vector<std::string_view>& fields) {
    constexpr const char* kForm = "start:stop:count[:log]";
    if (fields.size() != 3 && fields.size() != 4) {
      fail(
          fmt::format("expected a range start:stop:count or start:stop:count:log (3 or 4 fields "
                      "separated by ':'), got {} fields",
                      fields.size()));
    }
    const bool log = fields.size() == 4;
    if (log && trim(fields[3]) != "log") {
      fail(fmt::format("expected start:stop:count:log, got '{}' as the fourth field",
                       io::echoed(trim(fields[3]))));
    }
    const double start = number(fields[0], "start", kForm);
    const double stop = number(fields[1], "stop", kForm);
    const std::string count_text(trim(fields[2]));
    const std::uint64_t count = parse_count_field(count_text);
    if (log && !(start > 0.0 && stop > 0.0)) {
      fail(fmt::format("a log range needs start > 0 and stop > 0, got start = {}, stop = {}",
                       format_number(start), format_number(stop)));
    }
    param_.kind = log ? ParamKind::kLog : ParamKind::kLinear;
    std::vector<double> values{start};
    if (count >= 2) {
      const std::vector<double> inner =
          log ? log_inner(*parse_decimal(trim(fields[0])), *parse_decimal(trim(fields[1])), start,
                          stop, count)
              : linear_inner(*parse_decimal(trim(fields[0])), *parse_decimal(trim(fields[1])),
                             start, stop, count);
      values.insert(values.end(), inner.begin(), inner.end());
      values.push_back(stop);
    }
    for (double v : values) {
      if (!std::isfinite(v)) fail("a range value is not finite");
      param_.values.push_back(format_number(v));
    }
  }

  std::uint64_t parse_count_field(const std::string& text) const {
    bool digits =
        !text.empty() && text.size() <= 12 &&
        std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
    std::uint64_t count = 0;
    if (digits) std::from_chars(text.data(), text.data() + text.size(), count);
    if (!digits || count < 1 || count > kMaxCount) {
      fail(
          fmt::format("count: expected a whole number from 1 to {} (the number of points, both "
                      "ends included), got '{}'",
                      kMaxCount, io::echoed(text)));
    }
    return count;
  }

  static std::vector<double> linear_inner(const Decimal& a, const Decimal& b, double start,
                                          double stop, std::uint64_t count) {
    if (auto exact = exact_linear(a, b, count)) return *exact;
    std::vector<double> values;
    const auto n1 = static_cast<double>(count - 1);
    for (std::uint64_t i = 1; i + 1 < count; ++i) {
      const auto k = static_cast<double>(i);
      values.push_back((start * (n1 - k) + stop * k) / n1);
    }
    return values;
  }

  /// Geometric interior points. Where start * 10^k is a point with a whole k (decades, such as
  /// 0.001:1:4), it is the decimal as written shifted by k, so exactly 0.01, 0.1.
  static std::vector<double> log_inner(const Decimal& a, const Decimal& b, double start,
                                       double stop, std::uint64_t count) {
    std::vector<double> values;
    const bool decades = a.digits == b.digits;  // stop = start * 10^(b.exponent - a.exponent)
    const long decade_span = b.exponent - a.exponent;
    const double l0 = std::log10(start);
    const double l1 = std::log10(stop);
    const auto n1 = static_cast<long long>(count - 1);
    for (long long i = 1; i < n1; ++i) {
      if (decades && (decade_span * i) % n1 == 0) {
        values.push_back(decimal_to_double(decimal_text(a, decade_span * i / n1)));
      } else {
        const auto k = static_cast<double>(i);
        const auto n = static_cast<double>(n1);
        values.push_back(std::pow(10.0, (l0 * (n - k) + l1 * k) / n));
      }
    }
    return values;
  }

  void parse_random(std::string_view head, const std::vector<std::string_view>& fields) {
    const bool normal = head == "normal";
    const bool log = head == "loguniform";
    const char* form = normal ? "normal:mean:sd" : log ? "loguniform:lo:hi" : "uniform:lo:hi";
    if (fields.size() != 3) {
      fail(fmt::format("expected {} (3 fields separated by ':'), got {} fields", form,
                       fields.size()));
    }
    param_.kind = normal ? ParamKind::kNormal : log ? ParamKind::kLogUniform : ParamKind::kUniform;
    param_.a = number(fields[1], normal ? "mean" : "lo", form);
    param_.b = number(fields[2], normal ? "sd" : "hi", form);
    if (normal) {
      if (!(param_.b > 0.0)) {
        fail(fmt::format("normal:mean:sd needs sd > 0, got sd = {}", format_number(param_.b)));
      }
      return;
    }
    // The bounds' order first, as for uniform; then what only the log form needs.
    if (!(param_.a < param_.b)) {
      fail(fmt::format("{} needs lo < hi, got lo = {}, hi = {}", form, format_number(param_.a),
                       format_number(param_.b)));
    }
    if (log && !(param_.a > 0.0)) {
      fail(fmt::format("loguniform:lo:hi needs lo > 0 (ln x is drawn uniformly between ln lo and "
                       "ln hi), got lo = {}",
                       format_number(param_.a)));
    }
    // ln hi - ln lo is at most about 1454 for positive finite doubles: always finite.
    if (!log && !std::isfinite(param_.b - param_.a)) {
      fail("uniform:lo:hi: hi - lo is too large to be a finite number");
    }
  }

  Param param_;
};

}  // namespace

std::string format_number(double x) { return fmt::format("{}", x); }

std::optional<double> parse_number(std::string_view text) {
  const std::optional<Decimal> d = parse_decimal(text);
  if (!d) return std::nullopt;
  const double v = decimal_to_double(decimal_text(*d));
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

Param parse_param(const std::string& key, const std::string& spec) {
  if (key.empty() || key.front() == '.' || key.back() == '.' ||
      key.find("..") != std::string::npos || key.find_first_of(" \t=") != std::string::npos) {
    throw SweepError(
        fmt::format("--param {}: expected key.path=SPEC with a dotted scenario key "
                    "such as vehicle.mass, got the key '{}'",
                    io::echoed_option(key + "=" + spec), io::echoed(key)));
  }
  return SpecParser(key, spec).parse();
}

Param parse_param(const std::string& argument) {
  const auto eq = argument.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw SweepError(
        fmt::format("--param {}: expected key.path=SPEC, e.g. vehicle.mass=0.8,1,1.2",
                    io::echoed_option(argument)));
  }
  return parse_param(argument.substr(0, eq), argument.substr(eq + 1));
}

namespace {
constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
}  // namespace

double quantile(const Param& param, double u) {
  if (!(u >= 0.0 && u < 1.0)) {
    throw std::invalid_argument(fmt::format("sweep::quantile: u = {} is not in [0, 1)", u));
  }
  if (param.kind == ParamKind::kUniform) {
    const double v = param.a + (param.b - param.a) * u;
    return v < param.b ? v : std::nextafter(param.b, param.a);
  }
  if (param.kind == ParamKind::kLogUniform) {
    // ln x uniform in [ln lo, ln hi). exp and log round (within an ulp or so in the C library),
    // so exp(ln lo) may fall just below lo, and a u near 1 may give hi or above (inf near the
    // largest double): both ends are clamped into [lo, hi).
    const double l0 = std::log(param.a);
    const double l1 = std::log(param.b);
    const double v = std::exp(l0 + (l1 - l0) * u);
    if (v < param.a) return param.a;
    return v < param.b ? v : std::nextafter(param.b, param.a);
  }
  throw std::invalid_argument(fmt::format(
      "sweep::quantile: --param {} is not uniform:lo:hi or loguniform:lo:hi",
      io::echoed_option(param.argument())));
}

double draw(const Param& param, std::mt19937_64& rng) {
  if (param.kind == ParamKind::kUniform || param.kind == ParamKind::kLogUniform) {
    // 53 random bits: u in [0, 1) on a grid of 2^-53, the same with any standard library.
    return quantile(param, static_cast<double>(rng() >> 11) * kTwoToMinus53);
  }
  // Box-Muller, one value from two draws: u1 in (0, 1], u2 in [0, 1).
  const double u1 = static_cast<double>((rng() >> 11) + 1) * kTwoToMinus53;
  const double u2 = static_cast<double>(rng() >> 11) * kTwoToMinus53;
  const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  return param.a + param.b * z;
}

std::string Shard::text() const { return fmt::format("{}/{}", index, count); }

std::uint64_t parse_count(const std::string& text, std::uint64_t min, std::uint64_t max,
                          const std::string& what) {
  bool ok = !text.empty() && text.size() <= 20 &&
            std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
  std::uint64_t value = 0;
  if (ok) ok = std::from_chars(text.data(), text.data() + text.size(), value).ec == std::errc{};
  if (!ok || value < min || value > max) {
    throw SweepError(
        fmt::format("{}: expected a whole number from {} to {}, got '{}'",
                    io::echoed_option(what), min, max, io::echoed(text)));
  }
  return value;
}

Shard parse_shard(const std::string& text, const std::string& what) {
  const auto slash = text.find('/');
  const auto bad = [&]() {
    return SweepError(
        fmt::format("{}: expected i/N with whole numbers 0 <= i < N (run the indices "
                    "with index % N == i), got '{}'",
                    io::echoed_option(what), io::echoed(text)));
  };
  if (slash == std::string::npos) throw bad();
  Shard s;
  try {
    s.index = parse_count(text.substr(0, slash), 0, 1'000'000'000, what);
    s.count = parse_count(text.substr(slash + 1), 1, 1'000'000'000, what);
  } catch (const SweepError&) {
    throw bad();
  }
  if (s.index >= s.count) throw bad();
  return s;
}

}  // namespace quadforce::sweep
