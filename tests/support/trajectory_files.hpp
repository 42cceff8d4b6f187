// Reading the trajectory files back in the tests, independently of the writers: trajectory.csv
// into doubles (std::from_chars), and trajectory.npy (format 1.0) by the letter of the NumPy
// spec, https://numpy.org/doc/stable/reference/generated/numpy.lib.format.html.
#pragma once

#include <bit>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <regex>
#include <string>
#include <system_error>
#include <vector>

namespace quadforce::testing_support {

inline std::vector<std::string> split_fields(const std::string& line, char separator = ',') {
  std::vector<std::string> fields;
  std::string::size_type start = 0;
  for (;;) {
    const auto at = line.find(separator, start);
    fields.push_back(line.substr(start, at - start));
    if (at == std::string::npos) return fields;
    start = at + 1;
  }
}

inline std::uint64_t bits_of(double v) { return std::bit_cast<std::uint64_t>(v); }

/// A trajectory.csv: the header's names and every row's numbers. `error` says what is wrong
/// (empty when the text parsed: every field a whole number text, as many fields as names).
struct CsvTable {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  std::string error;
};

inline CsvTable parse_csv(const std::string& text) {
  CsvTable t;
  std::string::size_type start = 0;
  std::size_t line_number = 0;
  while (start < text.size()) {
    const auto end = text.find('\n', start);
    if (end == std::string::npos) {
      t.error = "the last line has no newline";
      return t;
    }
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    ++line_number;
    if (line_number == 1) {
      t.names = split_fields(line);
      continue;
    }
    const std::vector<std::string> fields = split_fields(line);
    if (fields.size() != t.names.size()) {
      t.error = "line " + std::to_string(line_number) + ": " + std::to_string(fields.size()) +
                " fields";
      return t;
    }
    std::vector<double> row;
    for (const std::string& f : fields) {
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
      if (f.empty() || ec != std::errc() || ptr != f.data() + f.size()) {
        t.error = "line " + std::to_string(line_number) + ": not a number: '" + f + "'";
        return t;
      }
      row.push_back(v);
    }
    t.rows.push_back(std::move(row));
  }
  if (line_number == 0) t.error = "empty";
  return t;
}

/// A .npy file of a 1-D structured array, as the spec describes it. `error` says what is wrong.
struct NpyFile {
  int major = 0;
  int minor = 0;
  std::size_t header_length = 0;  ///< HEADER_LEN: the dict, its padding and the '\n'
  std::string dict;               ///< the header text without padding and newline
  std::vector<std::string> names;  ///< field names, in order
  std::vector<std::string> types;  ///< their type strings, e.g. "<f8"
  bool fortran_order = true;
  std::optional<std::size_t> rows;  ///< shape (rows,)
  std::string data;                 ///< everything after the header
  std::string error;

  std::size_t data_offset() const { return 10 + header_length; }

  /// The little-endian float64 of field `column` in element `row`.
  double value(std::size_t row, std::size_t column) const {
    const std::size_t at = (row * names.size() + column) * 8;
    std::uint64_t bits = 0;
    for (int i = 7; i >= 0; --i) {
      bits = (bits << 8) | static_cast<unsigned char>(data[at + static_cast<std::size_t>(i)]);
    }
    return std::bit_cast<double>(bits);
  }
};

inline NpyFile parse_npy(const std::string& bytes) {
  NpyFile f;
  if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0) {
    f.error = "no \\x93NUMPY magic";
    return f;
  }
  f.major = static_cast<unsigned char>(bytes[6]);
  f.minor = static_cast<unsigned char>(bytes[7]);
  f.header_length = static_cast<unsigned char>(bytes[8]) +
                    256u * static_cast<unsigned char>(bytes[9]);
  if (bytes.size() < f.data_offset()) {
    f.error = "shorter than its header";
    return f;
  }
  const std::string header = bytes.substr(10, f.header_length);
  f.data = bytes.substr(f.data_offset());
  if (header.empty() || header.back() != '\n') {
    f.error = "the header does not end with a newline";
    return f;
  }
  const auto close = header.rfind('}');
  if (close == std::string::npos || header.find_first_not_of(' ', close + 1) != header.size() - 1) {
    f.error = "the dict is not followed by spaces and the newline alone";
    return f;
  }
  f.dict = header.substr(0, close + 1);
  static const std::regex whole(
      R"(\{'descr': \[(.*)\], 'fortran_order': (True|False), 'shape': \(([0-9]+),\), \})");
  std::smatch m;
  if (!std::regex_match(f.dict, m, whole)) {
    f.error = "the dict is not {'descr': [...], 'fortran_order': ..., 'shape': (N,), }: " + f.dict;
    return f;
  }
  f.fortran_order = m[2] == "True";
  f.rows = std::stoull(m[3]);
  const std::string descr = m[1];
  static const std::regex field(R"(\('([^']*)', '([^']*)'\)(, )?)");
  std::string::size_type consumed = 0;
  for (auto it = std::sregex_iterator(descr.begin(), descr.end(), field);
       it != std::sregex_iterator(); ++it) {
    if (static_cast<std::size_t>(it->position()) != consumed) break;
    f.names.push_back((*it)[1]);
    f.types.push_back((*it)[2]);
    consumed += static_cast<std::size_t>(it->length());
  }
  if (consumed != descr.size()) f.error = "descr is not a list of (name, type): " + descr;
  return f;
}

}  // namespace quadforce::testing_support
