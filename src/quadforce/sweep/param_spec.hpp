// One swept parameter: `--param key.path=SPEC`, where SPEC is a list, a linear or log range,
// or a random distribution. The forms and their rules are documented in docs/sweeps.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace quadforce::sweep {

/// A bad --param, --shard, sweep file or set of shards. what() is the whole user-facing message.
class SweepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ParamKind {
  kList,     ///< a,b,c
  kLinear,   ///< start:stop:count
  kLog,      ///< start:stop:count:log
  kUniform,     ///< uniform:lo:hi
  kNormal,      ///< normal:mean:sd
  kLogUniform,  ///< loguniform:lo:hi (ln x uniform in [ln lo, ln hi))
};

struct Param {
  std::string key;   ///< dotted scenario key, e.g. vehicle.mass
  std::string spec;  ///< SPEC exactly as given
  ParamKind kind = ParamKind::kList;
  /// List and ranges: the values, in order, as override texts (numbers in shortest form).
  std::vector<std::string> values;
  double a = 0.0;  ///< uniform, loguniform: lo; normal: mean
  double b = 0.0;  ///< uniform, loguniform: hi; normal: sd

  bool is_random() const {
    return kind == ParamKind::kUniform || kind == ParamKind::kNormal ||
           kind == ParamKind::kLogUniform;
  }
  /// "key=SPEC", as on the command line (and in messages).
  std::string argument() const { return key + "=" + spec; }
};

/// Parses a --param argument "key.path=SPEC" (throws SweepError naming the argument).
Param parse_param(const std::string& argument);
/// Parses SPEC for `key` (throws SweepError naming "--param key=SPEC").
Param parse_param(const std::string& key, const std::string& spec);

/// One draw of a random param from `rng`. uniform: lo + (hi - lo) u, in [lo, hi), from one
/// engine output (u = (x >> 11) 2^-53). loguniform: exp(ln lo + (ln hi - ln lo) u) with the
/// same u (one engine output), kept in [lo, hi) (a rounding below lo gives lo, one at or above
/// hi the double below hi). normal: Box-Muller from two engine outputs, unclipped.
double draw(const Param& param, std::mt19937_64& rng);
/// The value of a uniform or loguniform param at u in [0, 1): what draw() returns for the u of
/// its engine output, in [lo, hi) for every such u (uniform: lo at u = 0; loguniform:
/// exp(ln lo), lo to the rounding of exp and ln). Throws std::invalid_argument for another kind
/// or a u outside [0, 1).
double quantile(const Param& param, double u);

/// The shortest text that reads back as exactly `x` (fmt "{}").
std::string format_number(double x);
/// A finite number written in decimal (optional sign, digits, '.', exponent), the whole text;
/// nullopt otherwise.
std::optional<double> parse_number(std::string_view text);

/// `--shard i/N`: this process runs the sweep's runs with index % count == index.
struct Shard {
  std::size_t index = 0;
  std::size_t count = 1;
  std::string text() const;  ///< "i/N"
  bool operator==(const Shard&) const = default;
};

/// Parses "i/N" with 0 <= i < N (throws SweepError naming `what`, e.g. "--shard 3/2").
Shard parse_shard(const std::string& text, const std::string& what);

/// Parses a whole number in [min, max] (decimal digits only); throws SweepError naming `what`.
std::uint64_t parse_count(const std::string& text, std::uint64_t min, std::uint64_t max,
                          const std::string& what);

}  // namespace quadforce::sweep
