// trajectory.npy: the trajectory as a NumPy .npy file (format version 1.0): a 1-D structured
// array with one field per trajectory column of the run's layout (trajectory_columns.hpp, in the
// same order as the CSV), each a little-endian float64 ('<f8'), one element per output sample. The values are the
// doubles of the CSV, bit for bit (force_control_engaged as 0.0 / 1.0):
//   numpy.load("trajectory.npy")["f_contact"]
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

/// The file's header for `rows` samples of `layout`'s columns: the magic "\x93NUMPY", version
/// 1.0, the header length (little-endian uint16) and the dict
///   {'descr': [('t', '<f8'), ...], 'fortran_order': False, 'shape': (rows,), }
/// padded with spaces and ended by '\n' so that the data starts at a multiple of 64 bytes. The
/// text is the one numpy.save writes for such an array, including the spare spaces it leaves
/// for a shape of up to 21 digits: the header has the same length for every row count.
std::string trajectory_npy_header(std::size_t rows, const TrajectoryLayout& layout = {});

/// Collects the .npy file in memory, so that nothing reaches the disk unless the run succeeds:
/// room for the header, then each sample's row of raw little-endian doubles appended to one
/// contiguous buffer. The header gets the final shape in file().
class TrajectoryNpy final : public SampleSink {
 public:
  /// The columns of `layout`. Reserves room for `expected_samples` rows up front
  /// (trajectory_samples() of the run's plan). More rows still fit.
  explicit TrajectoryNpy(std::size_t expected_samples = 0, const TrajectoryLayout& layout = {});
  void on_sample(const Sample& sample) override;

  std::size_t rows() const { return rows_; }
  /// The whole file: the header, written here for the rows so far, and the data. Valid until
  /// the next on_sample.
  std::string_view file();
  /// The data alone: rows() x columns little-endian doubles, row-major.
  std::string_view data() const { return buffer_.view().substr(header_bytes_); }
  std::size_t size_bytes() const { return buffer_.size(); }
  const TrajectoryLayout& layout() const { return layout_; }
  /// Memory (and file size) of `samples` rows of `layout`: the header and its row_bytes() per
  /// row.
  static std::uint64_t memory_bytes(std::uint64_t samples, const TrajectoryLayout& layout = {});

  /// A row of the core columns alone (TrajectoryLayout{}.row_bytes()).
  static constexpr std::size_t kRowBytes = kTrajectoryColumnCount * sizeof(double);

 private:
  TrajectoryLayout layout_;
  std::vector<TrajectoryColumn> extra_;  // the layout's columns after the core ones
  std::size_t row_bytes_;
  ByteBuffer buffer_;
  std::size_t header_bytes_ = 0;
  std::size_t rows_ = 0;
};

}  // namespace quadforce::io
