// The log-uniform SPEC, loguniform:lo:hi: its parse rules and messages, draws that stay in
// [lo, hi) whatever exp and log round to, ln x uniform (checked against the standard error of a
// uniform mean), one engine output per draw like uniform, and a sweep that repeats from its
// sweep.yaml, through the library and through the CLI.
#include <gtest/gtest.h>

#include "quadforce/sweep/compare.hpp"
#include "quadforce/sweep/param_spec.hpp"
#include "support/text_assertions.hpp"
#include "sweep/sweep_cli_fixture.hpp"
#include "sweep/sweep_support.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using quadforce::sweep::draw;
using quadforce::sweep::Param;
using quadforce::sweep::ParamKind;
using quadforce::sweep::parse_param;
using quadforce::sweep::quantile;
using quadforce::sweep::SweepError;
using quadforce::sweep::SweepPlan;
using quadforce::sweep_test::lines_of;
using quadforce::sweep_test::short_sweep;
using quadforce::testing_support::contains;
using quadforce::testing_support::error_message;
using quadforce::testing_support::starts_with;

constexpr double kMax = std::numeric_limits<double>::max();
constexpr double kTrueMin = std::numeric_limits<double>::denorm_min();
/// The largest u a draw can have: (2^53 - 1) 2^-53.
constexpr double kLastU = 1.0 - 1.0 / 9007199254740992.0;

TEST(LogUniformSpec, Parses) {
  const Param p = parse_param("environment.surface.stiffness=loguniform:100:100000");
  EXPECT_EQ(p.kind, ParamKind::kLogUniform);
  EXPECT_TRUE(p.is_random());
  EXPECT_EQ(p.key, "environment.surface.stiffness");
  EXPECT_EQ(p.spec, "loguniform:100:100000");
  EXPECT_EQ(p.a, 100.0);
  EXPECT_EQ(p.b, 100000.0);
  EXPECT_TRUE(p.values.empty());
  // Numbers as for every form: exponents, spaces around fields; the SPEC is kept as written.
  const Param q = parse_param("k= loguniform : 1e-3 : 2.5E2 ");
  EXPECT_EQ(q.kind, ParamKind::kLogUniform);
  EXPECT_EQ(q.a, 0.001);
  EXPECT_EQ(q.b, 250.0);
  EXPECT_EQ(q.argument(), "k= loguniform : 1e-3 : 2.5E2 ");
  // The whole range of positive doubles is allowed: ln hi - ln lo is about 1454, finite.
  const Param wide = parse_param("k=loguniform:5e-324:1.7976931348623157e308");
  EXPECT_EQ(wide.a, kTrueMin);
  EXPECT_EQ(wide.b, kMax);
}

void expect_rejected(const std::string& spec, const std::string& message) {
  SCOPED_TRACE(spec);
  const auto m = error_message<SweepError>([&] { parse_param("k", spec); });
  ASSERT_TRUE(m.has_value()) << "accepted";
  EXPECT_EQ(*m, "--param k=" + spec + ": " + message);
}

TEST(LogUniformSpec, MalformedSpecsAreRejectedWithTheReason) {
  expect_rejected("loguniform:0:1",
                  "loguniform:lo:hi needs lo > 0 (ln x is drawn uniformly between ln lo and ln "
                  "hi), got lo = 0");
  expect_rejected("loguniform:-10:-1",
                  "loguniform:lo:hi needs lo > 0 (ln x is drawn uniformly between ln lo and ln "
                  "hi), got lo = -10");
  expect_rejected("loguniform:-0:1e-9",
                  "loguniform:lo:hi needs lo > 0 (ln x is drawn uniformly between ln lo and ln "
                  "hi), got lo = -0");
  expect_rejected("loguniform:2:1", "loguniform:lo:hi needs lo < hi, got lo = 2, hi = 1");
  expect_rejected("loguniform:1:1", "loguniform:lo:hi needs lo < hi, got lo = 1, hi = 1");
  expect_rejected("loguniform:1",
                  "expected loguniform:lo:hi (3 fields separated by ':'), got 2 fields");
  expect_rejected("loguniform:1:2:3",
                  "expected loguniform:lo:hi (3 fields separated by ':'), got 4 fields");
  expect_rejected("loguniform:a:2",
                  "lo: expected a finite number in loguniform:lo:hi, got 'a'");
  expect_rejected("loguniform:1:.inf",
                  "hi: expected a finite number in loguniform:lo:hi, got '.inf'");
  expect_rejected("loguniform:1:1e999",
                  "hi: expected a finite number in loguniform:lo:hi, got '1e999'");
  expect_rejected("loguniform:1:",
                  "hi: expected a finite number in loguniform:lo:hi, got ''");
  // An unknown kind's message lists the new form among the others.
  expect_rejected("log_uniform:1:2",
                  "unknown kind 'log_uniform'; expected a list a,b,c, a range start:stop:count "
                  "or start:stop:count:log, uniform:lo:hi, loguniform:lo:hi or normal:mean:sd");
}

TEST(LogUniformSpec, QuantileStaysInTheHalfOpenRange) {
  // u = 0 gives lo (to the rounding of exp and ln) and the largest u stays below hi, for
  // bounds where exp(ln lo) or exp(ln hi) round away from the bound (the extremes of the
  // doubles, neighbouring doubles).
  const std::vector<std::pair<double, double>> bounds{
      {100.0, 100000.0},  {0.1, 0.3},  {1e-300, 1e300},       {kTrueMin, kMax},
      {kTrueMin, 1.0},    {1.0, kMax}, {kMax / 2.0, kMax},    {1.0, std::nextafter(1.0, 2.0)},
      {0.7, std::nextafter(0.7, 1.0)}, {3.0, std::nextafter(std::nextafter(3.0, 4.0), 4.0)}};
  std::size_t clamped = 0;
  for (const auto& [lo, hi] : bounds) {
    SCOPED_TRACE(quadforce::sweep::format_number(lo) + " " + quadforce::sweep::format_number(hi));
    Param p = parse_param("k", "loguniform:1:2");
    p.a = lo;
    p.b = hi;
    // u = 0 is exp(ln lo): lo up to the rounding of ln lo (an absolute error of about
    // |ln lo| eps, so a relative one in x) and of exp (eps); never below lo (clamped).
    const double eps = std::numeric_limits<double>::epsilon();
    EXPECT_GE(quantile(p, 0.0), lo);
    EXPECT_LE(quantile(p, 0.0), lo * (1.0 + (std::abs(std::log(lo)) + 2.0) * eps));
    for (const double u : {0.0, 1e-16, 0.25, 0.5, 0.75, 1.0 - 1e-16, kLastU}) {
      const double x = quantile(p, u);
      EXPECT_GE(x, lo) << u;
      EXPECT_LT(x, hi) << u;
    }
    // The formula without its clamps, at the two ends of u.
    const double l0 = std::log(lo);
    const double l1 = std::log(hi);
    if (std::exp(l0) < lo || !(std::exp(l0 + (l1 - l0) * kLastU) < hi)) ++clamped;
  }
  // The clamps are not dead code: for some of these bounds the bare formula leaves [lo, hi).
  EXPECT_GT(clamped, 0u);
  // One double in [lo, hi): every draw is lo.
  Param one = parse_param("k", "loguniform:1:2");
  one.b = std::nextafter(1.0, 2.0);
  std::mt19937_64 rng(3);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(draw(one, rng), 1.0);
  // Monotone in u on a fine grid, as the inverse of a distribution function must be.
  const Param p = parse_param("k", "loguniform:100:100000");
  double previous = quantile(p, 0.0);
  for (int i = 1; i < 10000; ++i) {
    const double x = quantile(p, i / 10000.0);
    EXPECT_GE(x, previous) << i;
    previous = x;
  }
  EXPECT_THROW(quantile(p, 1.0), std::invalid_argument);
  EXPECT_THROW(quantile(p, -0.1), std::invalid_argument);
  EXPECT_THROW(quantile(parse_param("k", "normal:0:1"), 0.5), std::invalid_argument);
}

TEST(LogUniformSpec, DrawsAreInRangeAndTheirLogIsUniform) {
  // Over three decades, 100 to 100000 N/m: ln x uniform on [ln lo, ln hi), so the mean of ln x
  // is (ln lo + ln hi) / 2 with standard error (ln hi - ln lo) / sqrt(12 N), and each decade
  // holds a third of the draws, with binomial standard error sqrt(p (1 - p) / N). 5 sigma each.
  const Param p = parse_param("k", "loguniform:100:100000");
  constexpr int kN = 100000;
  const double l0 = std::log(100.0);
  const double l1 = std::log(100000.0);
  std::mt19937_64 rng(2026);
  double sum_log = 0.0;
  int decade[3] = {0, 0, 0};
  for (int i = 0; i < kN; ++i) {
    const double x = draw(p, rng);
    ASSERT_GE(x, 100.0);
    ASSERT_LT(x, 100000.0);
    sum_log += std::log(x);
    ++decade[x < 1000.0 ? 0 : x < 10000.0 ? 1 : 2];
  }
  const double sigma_mean = (l1 - l0) / std::sqrt(12.0 * kN);
  EXPECT_NEAR(sum_log / kN, 0.5 * (l0 + l1), 5.0 * sigma_mean);
  const double p3 = 1.0 / 3.0;
  const double sigma_fraction = std::sqrt(p3 * (1.0 - p3) / kN);
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(static_cast<double>(decade[d]) / kN, p3, 5.0 * sigma_fraction) << "decade " << d;
  }
  // Not uniform in x: a uniform draw on [100, 100000) puts only 0.9 % below 1000.
  EXPECT_GT(decade[0], kN / 4);
}

TEST(LogUniformSpec, OneEngineOutputPerDrawAndReproducible) {
  // The same u as uniform: uniform:0:1 returns u itself (0 + 1 u), so a loguniform draw is
  // quantile(u) of that u, and both consume one engine output (the next values agree too).
  const Param log = parse_param("k", "loguniform:100:100000");
  const Param unit = parse_param("k", "uniform:0:1");
  std::mt19937_64 a(7);
  std::mt19937_64 b(7);
  for (int i = 0; i < 1000; ++i) {
    const double u = draw(unit, b);
    EXPECT_EQ(draw(log, a), quantile(log, u)) << i;
  }
  EXPECT_EQ(a(), b());
  // A seed gives the same draws; another seed other draws.
  std::mt19937_64 s1(5);
  std::mt19937_64 s2(5);
  std::mt19937_64 s3(6);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = draw(log, s1);
    EXPECT_EQ(x, draw(log, s2));
    differs = differs || x != draw(log, s3);
  }
  EXPECT_TRUE(differs);
}

TEST(LogUniformSweep, PlanDrawsAndTheSweepFileRoundTrip) {
  auto d = short_sweep(
      {"vehicle.mass=0.9,1.1", "environment.surface.stiffness=loguniform:100:100000"},
      {"duration=0.05"});
  d.samples = 3;
  d.seed = 9;
  const SweepPlan plan(d);
  EXPECT_EQ(plan.run_count(), 6u);
  // The plan's draws are draw() from one engine seeded with the seed, in run order.
  std::mt19937_64 rng(9);
  for (std::size_t r = 0; r < plan.run_count(); ++r) {
    const std::vector<std::string> v = plan.values(r);
    EXPECT_EQ(v[0], r < 3 ? "0.9" : "1.1");
    const double x = std::stod(v[1]);
    EXPECT_EQ(x, draw(d.params[1], rng)) << r;
    EXPECT_GE(x, 100.0);
    EXPECT_LT(x, 100000.0);
    EXPECT_EQ(plan.scenario(r).plant.surface.stiffness_N_per_m, x);
  }
  const std::string yaml =
      quadforce::sweep_test::yaml_of(plan, quadforce::sweep_test::results_of(plan, 1));
  EXPECT_TRUE(contains(yaml, "    spec: \"loguniform:100:100000\"\n")) << yaml;
  const quadforce::sweep::SweepFile file = quadforce::sweep::read_sweep_file(yaml, "s/sweep.yaml");
  ASSERT_EQ(file.definition.params.size(), 2u);
  EXPECT_EQ(file.definition.params[1].kind, ParamKind::kLogUniform);
  EXPECT_EQ(file.definition.params[1].a, 100.0);
  EXPECT_EQ(file.definition.params[1].b, 100000.0);
  const SweepPlan again(file.definition);
  EXPECT_EQ(quadforce::sweep::sweep_yaml(again, *file.results), yaml);
  for (std::size_t r = 0; r < plan.run_count(); ++r) EXPECT_EQ(again.values(r), plan.values(r));
}

TEST(LogUniformSweep, ResumeAndMergeTellItFromUniform) {
  // The same bounds drawn uniformly are another sweep (other values), for --resume and
  // sweep-merge; the same bounds spelt otherwise are the same sweep.
  const auto diff = [](const quadforce::sweep::SweepDefinition& a,
                       const quadforce::sweep::SweepDefinition& b) {
    return quadforce::sweep::sweep_difference(a, SweepPlan(a).base_scenario(), b,
                                              SweepPlan(b).base_scenario(),
                                              quadforce::sweep::ShardMatch::kCount);
  };
  auto a = short_sweep({"environment.surface.stiffness=loguniform:100:100000"}, {"duration=0.1"});
  a.samples = 2;
  auto b = a;
  b.params[0] = parse_param("environment.surface.stiffness=loguniform:1e2:1e5");
  EXPECT_EQ(diff(a, b), "");
  b.params[0] = parse_param("environment.surface.stiffness=uniform:100:100000");
  EXPECT_EQ(diff(a, b),
            "params --param environment.surface.stiffness=uniform:100:100000 instead of --param "
            "environment.surface.stiffness=loguniform:100:100000");
}

using quadforce::sweep_test::SweepCli;
using quadforce::sweep_test::with;
using quadforce::testing_support::read_file;

TEST_F(SweepCli, LogUniformSamplesEndToEnd) {
  const std::vector<std::string> args{
      "sweep",     "paper-force", "--set",  "duration=0.2",
      "--param",   "environment.surface.stiffness=loguniform:100:100000",
      "--samples", "5",           "--seed", "4"};
  // A bad bound writes nothing and says why.
  expect_failure({"sweep", "paper-force", "--param", "environment.surface.stiffness=loguniform:0:1",
                  "--samples", "2"},
                 {"--param environment.surface.stiffness=loguniform:0:1: loguniform:lo:hi needs "
                  "lo > 0"});
  const auto r = run(with(args, {"--out", "out"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = lines_of(read_file(path("out/results.csv")));
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_TRUE(starts_with(lines[0], "run,environment.surface.stiffness,"));
  std::mt19937_64 rng(4);
  const Param p = parse_param("environment.surface.stiffness=loguniform:100:100000");
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::string prefix = std::to_string(i - 1) + ",";
    ASSERT_TRUE(starts_with(lines[i], prefix)) << lines[i];
    const std::string value = lines[i].substr(prefix.size(), lines[i].find(',', prefix.size()) -
                                                                 prefix.size());
    // The value as the sweep wrote it: the draw, in shortest form that reads back exactly.
    EXPECT_EQ(std::stod(value), draw(p, rng)) << lines[i];
    EXPECT_GE(std::stod(value), 100.0);
    EXPECT_LT(std::stod(value), 100000.0);
  }
  EXPECT_TRUE(contains(read_file(path("out/sweep.yaml")),
                       "  - key: \"environment.surface.stiffness\"\n"
                       "    spec: \"loguniform:100:100000\"\n"));
  // The sweep file repeats it: the same results.csv.
  const auto again = run({"sweep", "out/sweep.yaml", "--out", "again"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(read_file(path("again/results.csv")), read_file(path("out/results.csv")));
}

}  // namespace
