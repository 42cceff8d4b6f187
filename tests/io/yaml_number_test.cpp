// yaml_number: the scenario reader's numbers must be exactly those of yaml-cpp's
// convert<double>, whose stringstream it skips for plain decimals.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <bit>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "quadforce/io/scenario_yaml.hpp"

namespace {

using quadforce::io::yaml_number;

std::optional<double> yaml_cpp_number(const std::string& text) {
  double value = 0.0;
  if (YAML::convert<double>::decode(YAML::Node(text), value)) return value;
  return std::nullopt;
}

/// The same answer, to the bit (so -0 is not 0), or both none.
void expect_as_yaml_cpp(const std::string& text) {
  const std::optional<double> expected = yaml_cpp_number(text);
  const std::optional<double> got = yaml_number(text);
  ASSERT_EQ(got.has_value(), expected.has_value()) << "'" << text << "'";
  if (got) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(*got), std::bit_cast<std::uint64_t>(*expected))
        << "'" << text << "': " << *got << " against " << *expected;
  }
}

TEST(YamlNumber, EdgeCasesReadAsYamlCppReadsThem) {
  for (const std::string text :
       {"0", "-0", "5", "-5", "007", "1.", "-1.", ".5", "-.5", "1.5e3", "1.5E-3", "1e+3", "2e",
        "2e+", "1e400", "-1e400", "1e-400", "4.9e-324", "2.2250738585072014e-308",
        "1.7976931348623157e308", "1.7976931348623159e308", "0.1", "0.30000000000000004",
        "123456789012345678901234567890", "+1", "+.5", "0x10", ".inf", "-.inf", ".nan", "nan",
        "inf", "1_000", "1,5", " 1", "1 ", "", "-", ".", "e5", "1e5.5", "1..2", "--1", "abc",
        "1.0.0", "1e-5x"}) {
    expect_as_yaml_cpp(text);
  }
}

TEST(YamlNumber, RandomDoublesInEveryWrittenFormReadAsYamlCppReadsThem) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::uint64_t> bits;
  std::uniform_real_distribution<double> unit(-1000.0, 1000.0);
  for (int i = 0; i < 3000; ++i) {
    const double any = std::bit_cast<double>(bits(rng));  // every exponent, NaN and inf too
    const double usual = unit(rng);
    for (const double x : {any, usual}) {
      for (const std::string& text : {fmt::format("{}", x), fmt::format("{:.17g}", x),
                                      fmt::format("{:.3e}", x), fmt::format("{:.25f}", x),
                                      fmt::format("{:.6}", x)}) {
        expect_as_yaml_cpp(text);
      }
    }
  }
}

}  // namespace
