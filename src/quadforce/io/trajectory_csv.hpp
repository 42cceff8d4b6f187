// trajectory.csv: one row per output sample, SI units, angles in rad. The columns are those of
// trajectory_columns.hpp, listed in docs/outputs.md: the 32 core columns, then the groups of the
// run's TrajectoryLayout.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/byte_buffer.hpp"
#include "quadforce/io/trajectory_columns.hpp"

namespace quadforce::io {

/// The header row (no trailing newline): the column names of `layout`, comma-separated.
std::string trajectory_csv_header(const TrajectoryLayout& layout = {});

/// Collects the CSV text in memory, so that nothing reaches the disk unless the run succeeds.
/// Numbers are written in their shortest exact form (fmt's "{}"), so the text is the same on
/// every run and reads back to the same doubles.
class TrajectoryCsv final : public SampleSink {
 public:
  /// The columns of `layout`. Reserves room for `expected_samples` rows up front
  /// (trajectory_samples() of the run's plan), so that the text is never moved while the run
  /// writes it. More rows still fit.
  explicit TrajectoryCsv(std::size_t expected_samples = 0, const TrajectoryLayout& layout = {});
  void on_sample(const Sample& sample) override;
  /// The text so far; valid until the next on_sample.
  std::string_view view() const { return buffer_.view(); }
  std::string text() const { return std::string(buffer_.view()); }
  std::size_t size_bytes() const { return buffer_.size(); }

  /// Memory the text of `samples` rows of `layout` takes, estimated at a typical field's length
  /// (a core row is 278 bytes on average in paper-force, and at most 800): what a run is checked
  /// against before it starts.
  static std::uint64_t memory_bytes(std::uint64_t samples, const TrajectoryLayout& layout = {});

  /// Longest field fmt's "{}" writes for a double, e.g. -2.2250738585072014e-308.
  static constexpr std::size_t kMaxFieldBytes = 24;

 private:
  ByteBuffer buffer_;  // contiguous; written through a pointer, a whole row at a time
  std::vector<TrajectoryColumn> extra_;  // the layout's columns after the core ones
  std::size_t max_row_bytes_;            // a row with every field at its longest
};

}  // namespace quadforce::io
