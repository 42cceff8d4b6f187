#include "quadforce/io/rotor_inputs_csv.hpp"

#include "quadforce/io/files.hpp"
#include "quadforce/io/input_limits.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <sstream>
#include <string_view>

namespace quadforce::io {
namespace {

constexpr const char* kHeader = "t,F_F,F_B,F_R,F_L";
/// The UTF-8 byte order mark that spreadsheets write at the start of a CSV export.
constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream s(line);
  for (std::string f; std::getline(s, f, ',');) fields.push_back(f);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

}  // namespace

std::vector<RotorInputRow> parse_rotor_inputs(const std::string& text, const std::string& origin) {
  std::vector<RotorInputRow> rows;
  // A leading BOM is no part of the header (spreadsheets write one): skipped.
  const std::string_view body = std::string_view(text).starts_with(kUtf8Bom)
                                    ? std::string_view(text).substr(kUtf8Bom.size())
                                    : std::string_view(text);
  std::stringstream in{std::string(body)};
  std::string line;
  long line_number = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trimmed(line).empty()) continue;
    if (!header_seen) {
      std::string compact;
      for (char ch : line) {
        if (ch != ' ' && ch != '\t') compact += ch;
      }
      if (compact != kHeader) {
        throw InputError(fmt::format("{}:{}: expected the header '{}', got '{}'", origin,
                                     line_number, kHeader, echoed(line)));
      }
      header_seen = true;
      continue;
    }
    const std::vector<std::string> fields = split(line);
    if (fields.size() != 5) {
      throw InputError(fmt::format("{}:{}: expected 5 comma-separated numbers (t,F_F,F_B,F_R,F_L),"
                                   " got {} fields", origin, line_number, fields.size()));
    }
    double values[5];
    static const char* names[5] = {"t", "F_F", "F_B", "F_R", "F_L"};
    for (std::size_t i = 0; i < 5; ++i) {
      const std::string f = trimmed(fields[i]);
      const char* end = f.data() + f.size();
      const auto [ptr, ec] = std::from_chars(f.data(), end, values[i]);
      if (f.empty() || ec != std::errc() || ptr != end || !std::isfinite(values[i])) {
        throw InputError(fmt::format("{}:{}: column {}: expected a finite number ({}), got '{}'",
                                     origin, line_number, names[i], i == 0 ? "s" : "N",
                                     echoed(f)));
      }
    }
    RotorInputRow row;
    row.t_s = values[0];
    row.rotor_forces_N = Vec4(values[1], values[2], values[3], values[4]);
    if (rows.empty() && row.t_s != 0.0) {
      throw InputError(fmt::format("{}:{}: column t: the first row must be at t = 0 s, got {} s",
                                   origin, line_number, row.t_s));
    }
    if (!rows.empty() && !(row.t_s > rows.back().t_s)) {
      throw InputError(fmt::format("{}:{}: column t: expected a time after {} s, got {} s", origin,
                                   line_number, rows.back().t_s, row.t_s));
    }
    rows.push_back(row);
  }
  if (!header_seen) throw InputError(fmt::format("{}: empty; expected the header '{}'", origin, kHeader));
  if (rows.empty()) throw InputError(fmt::format("{}: no rows after the header", origin));
  return rows;
}

std::vector<RotorInputRow> read_rotor_inputs(const std::string& path) {
  std::string text;
  try {
    text = read_text_file(path, kMaxCsvFileBytes, "rotor input file");
  } catch (const FileReadError& e) {
    throw InputError(e.what());
  }
  return parse_rotor_inputs(text, path);
}

}  // namespace quadforce::io
