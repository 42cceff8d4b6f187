#include "quadforce/io/trajectory_csv.hpp"

#include <fmt/compile.h>
#include <fmt/format.h>

#include <cmath>

#include "quadforce/io/trajectory_columns.hpp"

namespace quadforce::io {
namespace {

/// A whole row of `columns`: every field at its longest, each with its separator.
constexpr std::size_t max_row_bytes(std::size_t columns) {
  return columns * (TrajectoryCsv::kMaxFieldBytes + 1);
}
/// Up front, room for every row at its longest, as long as that stays below this; memory
/// reserved and never written is never touched. Past it the buffer grows (doubling).
constexpr std::size_t kMaxUpFrontBytes = std::size_t{256} << 20;
constexpr std::size_t kTypicalFieldBytes = 10;  // paper-force averages 278 bytes for 32 fields

/// Writes `v` as fmt's "{}" does: the shortest text that reads back to the same double.
inline char* write_number(char* out, double v) {
  // Exact integers of magnitude below 2^53 (zeros, flags, whole-number references) read back
  // from their plain digits, and no shorter text does, so "{}" writes exactly those digits
  // (it switches to exponent notation only from 1e16). fmt's integer path writes the same
  // text several times faster than its float path. -0 keeps its sign.
  constexpr double kTwoTo53 = 9007199254740992.0;
  if (std::fabs(v) < kTwoTo53) {
    const auto i = static_cast<long long>(v);
    if (static_cast<double>(i) == v) {
      if (i == 0) {
        if (std::signbit(v)) *out++ = '-';
        *out++ = '0';
        return out;
      }
      return fmt::format_to(out, FMT_COMPILE("{}"), i);
    }
  }
  // Into a raw pointer, with the format compiled: no iterator or buffer checks per character.
  return fmt::format_to(out, FMT_COMPILE("{}"), v);
}

}  // namespace

std::string trajectory_csv_header(const TrajectoryLayout& layout) {
  return trajectory_column_names(",", layout);
}

std::uint64_t TrajectoryCsv::memory_bytes(std::uint64_t samples, const TrajectoryLayout& layout) {
  return trajectory_csv_header(layout).size() + 1 +
         samples * layout.column_count() * kTypicalFieldBytes;
}

TrajectoryCsv::TrajectoryCsv(std::size_t expected_samples, const TrajectoryLayout& layout)
    : extra_(layout.extra_columns()), max_row_bytes_(max_row_bytes(layout.column_count())) {
  const std::string header = trajectory_csv_header(layout);
  const std::size_t rows_bytes =
      expected_samples <= kMaxUpFrontBytes / max_row_bytes_
          ? expected_samples * max_row_bytes_
          : expected_samples * layout.column_count() * kTypicalFieldBytes;
  buffer_.reserve(header.size() + 1 + rows_bytes);
  buffer_.append(header);
  buffer_.append("\n");
}

void TrajectoryCsv::on_sample(const Sample& s) {
  const TrajectoryRow row = trajectory_row(s);
  char* out = buffer_.claim(max_row_bytes_);
  for (const double v : row) {
    out = write_number(out, v);
    *out++ = ',';
  }
  for (const TrajectoryColumn& c : extra_) {
    out = write_number(out, c.value(s));
    *out++ = ',';
  }
  out[-1] = '\n';  // the last separator ends the row
  buffer_.commit(out);
}

}  // namespace quadforce::io
