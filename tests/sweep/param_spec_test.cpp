// --param SPEC forms: the exact values of lists and ranges, the random kinds, and a clear
// message for every malformed SPEC. Also --shard and the number helpers.
#include <gtest/gtest.h>

#include "quadforce/sweep/param_spec.hpp"
#include "support/text_assertions.hpp"

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace {

using quadforce::sweep::draw;
using quadforce::sweep::format_number;
using quadforce::sweep::Param;
using quadforce::sweep::ParamKind;
using quadforce::sweep::parse_number;
using quadforce::sweep::parse_param;
using quadforce::sweep::parse_shard;
using quadforce::sweep::SweepError;
using quadforce::testing_support::contains;
using quadforce::testing_support::error_message;
using Values = std::vector<std::string>;

Values values_of(const std::string& spec) { return parse_param("vehicle.mass", spec).values; }

TEST(SweepParamSpec, ListOfNumbersAndWords) {
  const Param p = parse_param("vehicle.mass=0.8,1,1.2");
  EXPECT_EQ(p.key, "vehicle.mass");
  EXPECT_EQ(p.spec, "0.8,1,1.2");
  EXPECT_EQ(p.kind, ParamKind::kList);
  EXPECT_FALSE(p.is_random());
  EXPECT_EQ(p.values, (Values{"0.8", "1", "1.2"}));
  EXPECT_EQ(p.argument(), "vehicle.mass=0.8,1,1.2");
  // Numbers in shortest round-trip form; words as written (validated later, like --set).
  EXPECT_EQ(values_of("0.50, 1e3 ,+2,-0.0,1E-3"), (Values{"0.5", "1000", "2", "-0", "0.001"}));
  EXPECT_EQ(parse_param("controller.derivative=error,measurement").values,
            (Values{"error", "measurement"}));
  EXPECT_EQ(values_of("5"), (Values{"5"}));
  EXPECT_EQ(values_of("null,x"), (Values{"null", "x"}));
  // Commas inside a flow list or mapping do not split.
  EXPECT_EQ(parse_param("initial.attitude=[0.01, 0, 0],[0.02,0,0]").values,
            (Values{"[0.01, 0, 0]", "[0.02,0,0]"}));
  EXPECT_EQ(parse_param("controller.altitude={kp: 20, kd: 8},{kp: 30}").values,
            (Values{"{kp: 20, kd: 8}", "{kp: 30}"}));
  // The text after the first '=' is the SPEC, '=' included.
  EXPECT_EQ(parse_param("name=a=b").values, (Values{"a=b"}));
}

TEST(SweepParamSpec, LinearRangeIncludesBothEndsExactly) {
  const Param p = parse_param("environment.surface.stiffness=500:5000:10");
  EXPECT_EQ(p.kind, ParamKind::kLinear);
  EXPECT_EQ(p.values, (Values{"500", "1000", "1500", "2000", "2500", "3000", "3500", "4000", "4500",
                              "5000"}));
  EXPECT_EQ(values_of("0:1:5"), (Values{"0", "0.25", "0.5", "0.75", "1"}));
  // Interior points are the doubles nearest to the decimal values, not accumulated steps.
  EXPECT_EQ(values_of("0.5:1.5:11"),
            (Values{"0.5", "0.6", "0.7", "0.8", "0.9", "1", "1.1", "1.2", "1.3", "1.4", "1.5"}));
  EXPECT_EQ(values_of("0.1:0.7:7"), (Values{"0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7"}));
  EXPECT_EQ(values_of("1e-3:1e-2:10"), (Values{"0.001", "0.002", "0.003", "0.004", "0.005", "0.006",
                                               "0.007", "0.008", "0.009", "0.01"}));
  EXPECT_EQ(values_of("-1:1:5"), (Values{"-1", "-0.5", "0", "0.5", "1"}));
  EXPECT_EQ(values_of("1:0:3"), (Values{"1", "0.5", "0"}));  // descending
  EXPECT_EQ(values_of("0:1:3"), (Values{"0", "0.5", "1"}));
  EXPECT_EQ(values_of("1:2:2"), (Values{"1", "2"}));
  EXPECT_EQ(values_of("0:10:3"), (Values{"0", "5", "10"}));
  EXPECT_EQ(values_of("0:1:4"),
            (Values{"0", format_number(1.0 / 3.0), format_number(2.0 / 3.0), "1"}));
  // Count 1: just start (stop is still checked as a number).
  EXPECT_EQ(values_of("3:7:1"), (Values{"3"}));
  // End points are the numbers as given, even when the steps are not round.
  const Values odd = values_of("0.1:0.30000000000000004:3");
  EXPECT_EQ(odd.front(), "0.1");
  EXPECT_EQ(odd.back(), "0.30000000000000004");
  // More digits than the exact path takes: doubles, still exact at the ends.
  const Values many = values_of("0.123456789012345678901234:0.9:3");
  ASSERT_EQ(many.size(), 3u);
  EXPECT_EQ(many.front(), format_number(0.123456789012345678901234));
  EXPECT_EQ(many.back(), "0.9");
  EXPECT_NEAR(std::stod(many[1]), (0.123456789012345678901234 + 0.9) / 2.0, 1e-16);
  // Spaces around fields are ignored.
  EXPECT_EQ(values_of(" 1 : 2 : 3 "), (Values{"1", "1.5", "2"}));
}

TEST(SweepParamSpec, LogRange) {
  const Param p = parse_param("environment.surface.stiffness=100:100000:4:log");
  EXPECT_EQ(p.kind, ParamKind::kLog);
  EXPECT_EQ(p.values, (Values{"100", "1000", "10000", "100000"}));
  EXPECT_EQ(values_of("0.001:1:4:log"), (Values{"0.001", "0.01", "0.1", "1"}));
  EXPECT_EQ(values_of("2:2000:4:log"), (Values{"2", "20", "200", "2000"}));
  EXPECT_EQ(values_of("1:100:5:log"), (Values{"1", format_number(std::pow(10.0, 0.5)), "10",
                                              format_number(std::pow(10.0, 1.5)), "100"}));
  const Values v = values_of("1:10:3:log");
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0], "1");
  EXPECT_DOUBLE_EQ(std::stod(v[1]), std::sqrt(10.0));
  EXPECT_EQ(v[2], "10");
  // Not decades: geometric, exact ends.
  const Values g = values_of("3:7:3:log");
  EXPECT_EQ(g.front(), "3");
  EXPECT_EQ(g.back(), "7");
  EXPECT_DOUBLE_EQ(std::stod(g[1]), std::sqrt(21.0));
  EXPECT_EQ(values_of("5:9:1:log"), (Values{"5"}));
}

TEST(SweepParamSpec, RandomKinds) {
  const Param u = parse_param("vehicle.mass=uniform:0.9:1.1");
  EXPECT_EQ(u.kind, ParamKind::kUniform);
  EXPECT_TRUE(u.is_random());
  EXPECT_EQ(u.a, 0.9);
  EXPECT_EQ(u.b, 1.1);
  EXPECT_TRUE(u.values.empty());
  const Param n = parse_param("vehicle.mass=normal:1:0.05");
  EXPECT_EQ(n.kind, ParamKind::kNormal);
  EXPECT_EQ(n.a, 1.0);
  EXPECT_EQ(n.b, 0.05);
}

TEST(SweepParamSpec, DrawsAreReproducibleAndInRange) {
  const Param u = parse_param("vehicle.mass=uniform:500:5000");
  std::mt19937_64 a(0);
  std::mt19937_64 b(0);
  std::mt19937_64 c(1);
  double sum = 0.0;
  bool differs = false;
  for (int i = 0; i < 10000; ++i) {
    const double x = draw(u, a);
    EXPECT_EQ(x, draw(u, b));
    differs = differs || x != draw(u, c);
    EXPECT_GE(x, 500.0);
    EXPECT_LT(x, 5000.0);
    sum += x;
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(sum / 10000.0, 2750.0, 40.0);  // sd of the mean: 4500 / sqrt(12 * 1e4) = 13

  // The uniform transform is ours (53 bits of one engine output), so the first value is fixed
  // whatever the standard library.
  std::mt19937_64 first(0);
  const std::uint64_t x0 = first();
  std::mt19937_64 again(0);
  EXPECT_EQ(draw(u, again), 500.0 + 4500.0 * (static_cast<double>(x0 >> 11) / 9007199254740992.0));

  const Param n = parse_param("vehicle.mass=normal:10:2");
  std::mt19937_64 r(42);
  double s1 = 0.0;
  double s2 = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const double x = draw(n, r);
    s1 += x;
    s2 += x * x;
  }
  const double mean = s1 / 20000.0;
  EXPECT_NEAR(mean, 10.0, 0.06);  // sd of the mean: 2 / sqrt(2e4) = 0.014
  EXPECT_NEAR(std::sqrt(s2 / 20000.0 - mean * mean), 2.0, 0.06);
}

void expect_rejected(const std::string& argument, const std::vector<std::string>& parts) {
  SCOPED_TRACE(argument);
  const auto message = error_message<SweepError>([&] { parse_param(argument); });
  ASSERT_TRUE(message.has_value()) << "accepted";
  EXPECT_TRUE(quadforce::testing_support::starts_with(*message, "--param " + argument + ": "))
      << *message;
  for (const std::string& p : parts) EXPECT_TRUE(contains(*message, p));
}

TEST(SweepParamSpec, MalformedSpecsAreRejectedWithTheReason) {
  // Missing '=' or key.
  const auto no_eq = error_message<SweepError>([] { parse_param("vehicle.mass"); });
  ASSERT_TRUE(no_eq);
  EXPECT_EQ(*no_eq, "--param vehicle.mass: expected key.path=SPEC, e.g. vehicle.mass=0.8,1,1.2");
  EXPECT_TRUE(error_message<SweepError>([] { parse_param("=1,2"); }));
  expect_rejected("vehicle..mass=1", {"expected key.path=SPEC", "the key 'vehicle..mass'"});
  expect_rejected("vehicle.mass.=1", {"the key 'vehicle.mass.'"});
  // Empty SPEC and empty list items.
  expect_rejected("vehicle.mass=", {"empty SPEC", "a list a,b,c", "start:stop:count"});
  expect_rejected("vehicle.mass=1,,2", {"item 2 of 3 in the list is empty"});
  expect_rejected("vehicle.mass=1,2,", {"item 3 of 3 in the list is empty"});
  expect_rejected("vehicle.mass=,", {"item 1 of 2 in the list is empty"});
  // Ranges: non-numbers, wrong number of fields, count.
  expect_rejected("vehicle.mass=a1:2:3", {"start: expected a finite number", "got 'a1'"});
  expect_rejected("vehicle.mass=1:x2:3", {"stop: expected a finite number", "got 'x2'"});
  expect_rejected("vehicle.mass=1:.inf:3", {"stop: expected a finite number", "got '.inf'"});
  expect_rejected("vehicle.mass=1:1e999:3", {"stop: expected a finite number"});
  expect_rejected("vehicle.mass=1:2", {"3 or 4 fields", "got 2 fields"});
  expect_rejected("vehicle.mass=1:2:3:log:5", {"got 5 fields"});
  expect_rejected("vehicle.mass=1:2:0", {"count: expected a whole number from 1", "got '0'"});
  expect_rejected("vehicle.mass=1:2:2.5", {"count: expected a whole number", "got '2.5'"});
  expect_rejected("vehicle.mass=1:2:-3", {"count: expected a whole number", "got '-3'"});
  expect_rejected("vehicle.mass=1:2:x", {"count: expected a whole number", "got 'x'"});
  expect_rejected("vehicle.mass=1:2:", {"count: expected a whole number", "got ''"});
  expect_rejected("vehicle.mass=1:2:99999999999",
                  {"count: expected a whole number from 1 to 10000000"});
  expect_rejected("vehicle.mass=1:2:3:lin", {"expected start:stop:count:log", "'lin'"});
  // Log ranges need positive bounds.
  expect_rejected("vehicle.mass=0:1:3:log",
                  {"a log range needs start > 0 and stop > 0", "start = 0, stop = 1"});
  expect_rejected("vehicle.mass=1:-1:3:log", {"start > 0 and stop > 0"});
  // Random kinds.
  expect_rejected("vehicle.mass=uniform:2:1", {"uniform:lo:hi needs lo < hi", "lo = 2, hi = 1"});
  expect_rejected("vehicle.mass=uniform:1:1", {"needs lo < hi"});
  expect_rejected("vehicle.mass=uniform:1", {"expected uniform:lo:hi", "got 2 fields"});
  expect_rejected("vehicle.mass=uniform:1:2:3", {"expected uniform:lo:hi", "got 4 fields"});
  expect_rejected("vehicle.mass=uniform:a:2", {"lo: expected a finite number in uniform:lo:hi"});
  expect_rejected("vehicle.mass=uniform:-1e308:1e308", {"too large"});
  expect_rejected("vehicle.mass=normal:1:0", {"normal:mean:sd needs sd > 0", "sd = 0"});
  expect_rejected("vehicle.mass=normal:1:-2", {"sd > 0"});
  expect_rejected("vehicle.mass=normal:x:1", {"mean: expected a finite number in normal:mean:sd"});
  // Unknown kinds.
  expect_rejected("vehicle.mass=gauss:0:1",
                  {"unknown kind 'gauss'", "uniform:lo:hi", "normal:mean:sd"});
  expect_rejected("vehicle.mass=lognormal:0:1", {"unknown kind 'lognormal'"});
}

TEST(SweepParamSpec, Numbers) {
  EXPECT_EQ(format_number(0.1), "0.1");
  EXPECT_EQ(format_number(1000.0), "1000");
  EXPECT_EQ(format_number(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(parse_number("1e3"), 1000.0);
  EXPECT_EQ(parse_number("-.5"), -0.5);
  EXPECT_EQ(parse_number("5."), 5.0);
  EXPECT_EQ(parse_number("0.30000000000000004"), 0.1 + 0.2);
  for (const char* bad : {"", "+", ".", "e3", "1e", "1e+", "0x10", "inf", "nan", ".inf", "1,5",
                          "1 2", "1e999", "abc"}) {
    EXPECT_FALSE(parse_number(bad).has_value()) << bad;
  }
}

TEST(SweepParamSpec, Shards) {
  EXPECT_EQ(parse_shard("0/1", "--shard"), (quadforce::sweep::Shard{0, 1}));
  EXPECT_EQ(parse_shard("2/3", "--shard"), (quadforce::sweep::Shard{2, 3}));
  EXPECT_EQ(parse_shard("15/16", "--shard").text(), "15/16");
  for (const char* bad : {"3/3", "1/0", "1", "a/b", "-1/2", "1/-2", "1/2/3", "/2", "1/", " 1/2"}) {
    SCOPED_TRACE(bad);
    const auto message = error_message<SweepError>([&] { parse_shard(bad, "--shard X"); });
    ASSERT_TRUE(message.has_value());
    EXPECT_TRUE(contains(*message, "--shard X: expected i/N with whole numbers 0 <= i < N"));
  }
}

}  // namespace

TEST(ParamSpec, ALongSpecIsEchoedBounded) {
  // A SPEC of megabytes was quoted whole, twice, in its error.
  const std::string huge(1'000'000, '9');
  for (const std::string& argument :
       {"vehicle.mass=1:2:" + huge, "vehicle.mass=uniform:x" + huge + ":1",
        "vehicle.mass=" + huge + "a:2:3", "=" + huge, "vehicle.mass=1:2:3:" + huge}) {
    try {
      quadforce::sweep::parse_param(argument);
      ADD_FAILURE() << "accepted";
    } catch (const quadforce::sweep::SweepError& e) {
      const std::string m = e.what();
      EXPECT_LT(m.size(), 500u) << m.substr(0, 500);
      EXPECT_NE(m.find("... ("), std::string::npos) << m.substr(0, 500);
    }
  }
}
