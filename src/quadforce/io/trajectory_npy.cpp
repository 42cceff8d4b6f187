#include "quadforce/io/trajectory_npy.hpp"

#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace quadforce::io {
namespace {

static_assert(std::endian::native == std::endian::little || std::endian::native == std::endian::big,
              "mixed-endian doubles are not supported");
static_assert(sizeof(double) == 8 && std::numeric_limits<double>::is_iec559);

constexpr std::size_t kAlignment = 64;      // the data starts at a multiple of this
constexpr std::size_t kPrefixBytes = 10;    // magic (6), version (2), header length (2)
constexpr std::size_t kShapeDigits = 21;    // numpy's GROWTH_AXIS_MAX_DIGITS

/// The header dict as numpy.save writes it (keys sorted, Python reprs), without padding.
std::string header_dict(std::size_t rows, const TrajectoryLayout& layout) {
  std::string descr;
  for (const TrajectoryColumn& c : layout.columns()) {
    descr += descr.empty() ? "[" : ", ";
    descr += "('";
    descr += c.name;
    descr += "', '<f8')";
  }
  descr += "]";
  const std::string count = std::to_string(rows);
  std::string dict = "{'descr': " + descr + ", 'fortran_order': False, 'shape': (" + count + ",), }";
  // Spare room so that the shape can grow in place, as numpy leaves it.
  if (count.size() < kShapeDigits) dict.append(kShapeDigits - count.size(), ' ');
  return dict;
}

inline void store_little_endian(char* out, double v) {
  std::uint64_t bits = std::bit_cast<std::uint64_t>(v);
  if constexpr (std::endian::native == std::endian::big) {
    std::uint64_t swapped = 0;
    for (int i = 0; i < 8; ++i) {
      swapped = (swapped << 8) | (bits & 0xffu);
      bits >>= 8;
    }
    bits = swapped;
  }
  std::memcpy(out, &bits, sizeof bits);
}

}  // namespace

std::string trajectory_npy_header(std::size_t rows, const TrajectoryLayout& layout) {
  const std::string dict = header_dict(rows, layout);
  // The dict, spaces, and '\n' (counted in the length), up to the next multiple of 64.
  const std::size_t unpadded = kPrefixBytes + dict.size() + 1;
  const std::size_t total = (unpadded + kAlignment - 1) / kAlignment * kAlignment;
  const std::size_t length = total - kPrefixBytes;
  if (length > 0xffff) throw std::length_error("trajectory.npy: header too long for format 1.0");
  std::string header("\x93NUMPY\x01\x00", 8);
  header += static_cast<char>(length & 0xffu);
  header += static_cast<char>(length >> 8);
  header += dict;
  header.append(total - unpadded, ' ');
  header += '\n';
  return header;
}

std::uint64_t TrajectoryNpy::memory_bytes(std::uint64_t samples, const TrajectoryLayout& layout) {
  return trajectory_npy_header(0, layout).size() + samples * layout.row_bytes();
}

TrajectoryNpy::TrajectoryNpy(std::size_t expected_samples, const TrajectoryLayout& layout)
    : layout_(layout), extra_(layout.extra_columns()), row_bytes_(layout.row_bytes()) {
  const std::string header = trajectory_npy_header(0, layout_);
  header_bytes_ = header.size();
  buffer_.reserve(header_bytes_ + expected_samples * row_bytes_);
  buffer_.append(header);  // rewritten with the final shape by file()
}

void TrajectoryNpy::on_sample(const Sample& s) {
  const TrajectoryRow row = trajectory_row(s);
  char* out = buffer_.claim(row_bytes_);
  for (std::size_t i = 0; i < row.size(); ++i) store_little_endian(out + 8 * i, row[i]);
  for (std::size_t i = 0; i < extra_.size(); ++i) {
    store_little_endian(out + 8 * (row.size() + i), extra_[i].value(s));
  }
  buffer_.commit(out + row_bytes_);
  ++rows_;
}

std::string_view TrajectoryNpy::file() {
  const std::string header = trajectory_npy_header(rows_, layout_);
  if (header.size() != header_bytes_) {
    // Only for a shape of more than 21 digits, which no run reaches.
    throw std::length_error("trajectory.npy: too many rows");
  }
  std::memcpy(buffer_.data(), header.data(), header.size());  // the buffer starts with it
  return buffer_.view();
}

}  // namespace quadforce::io
