// Run summaries compared as the tests of "the same bits" need: every metric of the table, the
// status and the divergence's cause, by their bits.
#pragma once

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <optional>
#include <string>

#include "quadforce/sim/metrics.hpp"

namespace quadforce::test {

inline std::optional<std::uint64_t> summary_bits(const std::optional<double>& x) {
  return x ? std::optional<std::uint64_t>(std::bit_cast<std::uint64_t>(*x)) : std::nullopt;
}

inline void expect_identical(const RunSummary& a, const RunSummary& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.status, b.status);
  for (const MetricField& m : metric_fields()) {
    EXPECT_EQ(summary_bits(m.value(a)), summary_bits(m.value(b))) << m.name;
  }
  EXPECT_EQ(a.diverged_cause, b.diverged_cause);
}

}  // namespace quadforce::test
