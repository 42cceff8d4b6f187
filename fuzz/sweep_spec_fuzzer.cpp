// Sweep arguments on arbitrary text: `--param key.path=SPEC` (sweep::parse_param), `--shard i/N`
// (parse_shard) and a count (parse_count) throw sweep::SweepError or give what docs/sweeps.md
// promises: the argument kept as given, a list or range of 1 to 10^7 values that read back as
// numbers, random params with finite bounds, uniform and loguniform draws in [lo, hi) (loguniform:
// 0 < lo), normal ones not NaN; 0 <= i < N for a shard.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "quadforce/sweep/param_spec.hpp"

using quadforce::fuzz::check;
using quadforce::fuzz::expect_only;
using quadforce::sweep::SweepError;

namespace {

/// Whether `text` is a range start:stop:COUNT[:log] of more than 10^5 points. Allowed up to
/// 10^7, but at ASan's speed such a range takes seconds, so the fuzzer would only report it as
/// slow; tests/fuzz replays the corpus (a range over the limit included).
bool huge_range(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) return false;
  std::vector<std::string> fields(1);
  for (std::size_t i = eq + 1; i < text.size(); ++i) {
    if (text[i] == ':') {
      fields.emplace_back();
    } else if (text[i] != ' ' && text[i] != '\t') {
      fields.back() += text[i];
    }
  }
  if (fields.size() != 3 && fields.size() != 4) return false;
  const std::string& count = fields[2];
  if (count.empty() || count.find_first_not_of("0123456789") != std::string::npos) return false;
  return count.size() > 6 || std::stoul(count) > 100'000;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = quadforce::fuzz::text_of(data, size);
  if (huge_range(text)) return 0;

  quadforce::sweep::Param p;
  if (expect_only<SweepError>("parse_param", [&] { p = quadforce::sweep::parse_param(text); })) {
    check(p.argument() == text, "parse_param does not keep the argument as given: " + p.argument());
    if (p.is_random()) {
      check(p.values.empty() && std::isfinite(p.a) && std::isfinite(p.b), "a random param's bounds");
      // uniform, loguniform: in [lo, hi) (loguniform: 0 < lo). normal: unclipped (an overflow
      // to inf is a rejected run, as documented), but never NaN.
      using quadforce::sweep::ParamKind;
      const bool bounded = p.kind == ParamKind::kUniform || p.kind == ParamKind::kLogUniform;
      check(p.kind != ParamKind::kLogUniform || p.a > 0.0, "a loguniform param with lo <= 0");
      std::mt19937_64 rng(1);
      for (int i = 0; i < 4; ++i) {
        const double x = quadforce::sweep::draw(p, rng);
        check(bounded ? (p.a <= x && x < p.b) : !std::isnan(x),
              "a draw out of its distribution's range: " + text);
      }
    } else {
      check(!p.values.empty() && p.values.size() <= 10'000'000, "a list or range of no values");
    }
  }

  quadforce::sweep::Shard shard;
  if (expect_only<SweepError>("parse_shard",
                              [&] { shard = quadforce::sweep::parse_shard(text, "--shard"); })) {
    check(shard.index < shard.count, "a shard index not below the count");
    check(quadforce::sweep::parse_shard(shard.text(), "--shard") == shard, "shard text round trip");
  }
  expect_only<SweepError>("parse_count", [&] {
    check(quadforce::sweep::parse_count(text, 1, 1000, "--samples") - 1 < 1000, "count bounds");
  });
  return 0;
}
