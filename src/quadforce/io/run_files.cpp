// A run directory read back (run_files.hpp).
#include "quadforce/io/run_files.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>
#include <system_error>

#include "quadforce/io/files.hpp"
#include "quadforce/io/input_limits.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/trajectory_columns.hpp"
#include "quadforce/io/trajectory_csv.hpp"
#include "quadforce/io/trajectory_npy.hpp"

namespace quadforce::io {

std::size_t TrajectoryTable::column(std::string_view name) {
  for (std::size_t i = 0; i < kTrajectoryColumnCount; ++i) {
    if (kTrajectoryColumns[i].name == name) return i;
  }
  throw std::invalid_argument(fmt::format("no trajectory column named {}", name));
}

std::optional<std::size_t> TrajectoryTable::find(std::string_view name) const {
  const std::vector<TrajectoryColumn> all = layout.columns();
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (all[i].name == name) return i;
  }
  return std::nullopt;
}

void TrajectoryTable::set_layout(const TrajectoryLayout& l) {
  layout = l;
  stride_ = l.column_count();
}

namespace {

/// The index of the first of `values` that is not finite or of magnitude above `limit`, or
/// values.size() if there is none.
std::size_t first_value_beyond(const std::vector<double>& values, double limit) {
  const auto bad = std::find_if(values.begin(), values.end(),
                                [&](double v) { return !(std::abs(v) <= limit); });
  return static_cast<std::size_t>(bad - values.begin());
}

}  // namespace

void TrajectoryTable::check(const Scenario& s) const {
  if (const TrajectoryLayout expected = trajectory_layout(s); layout != expected) {
    throw std::invalid_argument(fmt::format(
        "the trajectory's columns are not those of a run of its scenario: expected {} columns "
        "({}), found {} ({})",
        expected.column_count(), trajectory_column_names(",", expected), columns(),
        trajectory_column_names(",", layout)));
  }
  if (rows == 0) throw std::invalid_argument("the trajectory has no samples");
  const std::size_t c_t = column("t");
  if (values.size() != rows * stride_) {
    throw std::invalid_argument(fmt::format("the trajectory has {} values, expected {} rows of {}",
                                            values.size(), rows, stride_));
  }
  if (const std::size_t i = first_value_beyond(values, kMaxTrajectoryMagnitude);
      i < values.size()) {
    throw std::invalid_argument(fmt::format(
        "trajectory row {}: {} is {}, expected a finite number of magnitude at most {:g}",
        i / stride_ + 1, layout.columns()[i % stride_].name, values[i], kMaxTrajectoryMagnitude));
  }
  const double t_max = s.time.duration_s + 0.5 * s.time.physics_dt_s;
  double previous_t = -1.0;
  for (std::size_t r = 0; r < rows; ++r) {
    const double t = at(r, c_t);
    if (!(t >= 0.0) || !(t > previous_t)) {
      throw std::invalid_argument(fmt::format(
          "trajectory row {}: expected t >= 0 s and increasing, found {} after {}", r + 1, t,
          previous_t));
    }
    if (t > t_max) {
      throw std::invalid_argument(fmt::format(
          "trajectory row {}: t = {} s is after the end of the run (duration {} s)", r + 1, t,
          s.time.duration_s));
    }
    previous_t = t;
  }
}

TrajectoryTable trajectory_table(std::string_view data, const TrajectoryLayout& layout) {
  const std::size_t row_bytes = layout.row_bytes();
  if (data.size() % row_bytes != 0) {
    throw std::invalid_argument(
        fmt::format("expected whole rows of {} bytes, found {} bytes", row_bytes, data.size()));
  }
  TrajectoryTable t;
  t.set_layout(layout);
  t.rows = data.size() / row_bytes;
  // assign, not resize: GCC 12 sees a null dereference in resize's construction for some
  // column counts (a false positive, -Wnull-dereference, met adding a 33rd column).
  t.values.assign(t.rows * layout.column_count(), 0.0);
  // Little-endian float64 on disk; this program only builds for little-endian hosts (the
  // writer, trajectory_npy.cpp, stores the doubles' bytes the same way).
  static_assert(std::endian::native == std::endian::little);
  if (!data.empty()) std::memcpy(t.values.data(), data.data(), data.size());
  return t;
}

TrajectoryTable parse_trajectory_npy(std::string_view bytes, const std::string& origin) {
  const auto fail = [&](const std::string& why) -> FileReadError {
    return FileReadError(fmt::format("{}: {}", origin, why));
  };
  // The layout whose header the file starts with (a header has the same length for every
  // shape; layouts with other columns have other headers).
  std::optional<TrajectoryLayout> found;
  std::size_t header_bytes = 0;
  for (const TrajectoryLayout& layout : trajectory_layouts()) {
    const std::size_t length = trajectory_npy_header(0, layout).size();
    if (bytes.size() < length) continue;
    const std::size_t data_bytes = bytes.size() - length;
    const std::size_t rows = data_bytes / layout.row_bytes();
    if (bytes.substr(0, length) == trajectory_npy_header(rows, layout)) {
      found = layout;
      header_bytes = length;
      break;
    }
  }
  if (!found) {
    throw fail(fmt::format("expected a header that quadforce writes: the {} core columns of "
                           "docs/outputs.md and the groups of a layout ('<f8' each, in order), "
                           "with the file's number of rows",
                           kTrajectoryColumnCount));
  }
  const std::size_t data_bytes = bytes.size() - header_bytes;
  if (data_bytes % found->row_bytes() != 0) {
    throw fail(fmt::format("expected whole rows of {} bytes after the header, found {} bytes",
                           found->row_bytes(), data_bytes));
  }
  TrajectoryTable t = trajectory_table(bytes.substr(header_bytes), *found);
  const std::vector<double>& v = t.values;
  if (const std::size_t i = first_value_beyond(v, std::numeric_limits<double>::max());
      i < v.size()) {
    const std::size_t n = t.columns();
    const std::size_t c = i % n;
    throw fail(fmt::format("row {}, column {} ({}) is {}, expected a finite number", i / n + 1,
                           c + 1, found->columns()[c].name, v[i]));
  }
  return t;
}

TrajectoryTable read_trajectory_npy(const std::string& path) {
  return parse_trajectory_npy(read_text_file(path, kMaxTrajectoryFileBytes, "trajectory file"),
                              path);
}

TrajectoryTable parse_trajectory_csv(std::string_view text, const std::string& origin) {
  std::string_view rest(text);
  std::size_t line_no = 0;
  const auto next_line = [&]() -> std::string_view {
    const std::size_t nl = rest.find('\n');
    const std::string_view line = rest.substr(0, nl);
    rest = nl == std::string_view::npos ? std::string_view() : rest.substr(nl + 1);
    ++line_no;
    return line;
  };
  const std::string_view header = next_line();
  TrajectoryTable t;
  bool known = false;
  for (const TrajectoryLayout& layout : trajectory_layouts()) {
    if (header == trajectory_csv_header(layout)) {
      t.set_layout(layout);
      known = true;
      break;
    }
  }
  if (!known) {
    throw FileReadError(fmt::format(
        "{}:1: expected the header row {}, or it followed by the groups of docs/outputs.md",
        origin, trajectory_csv_header()));
  }
  const std::vector<TrajectoryColumn> names = t.layout.columns();
  const std::size_t n = names.size();
  while (!rest.empty()) {
    const std::string_view line = next_line();
    const char* p = line.data();
    const char* end = line.data() + line.size();
    for (std::size_t c = 0; c < n; ++c) {
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(p, end, v);
      const bool last = c + 1 == n;
      if (ec != std::errc() || (last ? ptr != end : (ptr == end || *ptr != ','))) {
        throw FileReadError(fmt::format("{}:{}: expected {} comma-separated numbers (column {}, "
                                        "{}, is not one)",
                                        origin, line_no, n, c + 1, names[c].name));
      }
      // from_chars reads nan, nan(...), inf and infinity in any case: numbers no run writes.
      if (!std::isfinite(v)) {
        throw FileReadError(fmt::format("{}:{}: column {} ({}) is {}, expected a finite number",
                                        origin, line_no, c + 1, names[c].name,
                                        std::string_view(p, static_cast<std::size_t>(ptr - p))));
      }
      t.values.push_back(v);
      p = last ? ptr : ptr + 1;
    }
    ++t.rows;
  }
  return t;
}

TrajectoryTable read_trajectory_csv(const std::string& path) {
  return parse_trajectory_csv(read_text_file(path, kMaxTrajectoryFileBytes, "trajectory file"),
                              path);
}

namespace {

constexpr const char* kNoManifest =
    "no .quadforce-manifest.json: not a complete output (a quadforce process is writing it now, "
    "a write into it was interrupted, or quadforce did not write it); wait, or write it again";

std::optional<OutputManifest> manifest_of(const std::string& dir) {
  try {
    return read_output_manifest(dir);
  } catch (const OutputError& e) {
    throw FileReadError(e.what());
  }
}

}  // namespace

OutputManifest read_checked_manifest(const std::string& dir,
                                     const std::vector<std::string>& required) {
  std::optional<OutputManifest> m = manifest_of(dir);
  if (!m) throw FileReadError(fmt::format("{}: {}", dir, kNoManifest));
  for (const std::string& name : required) {
    if (std::none_of(m->files.begin(), m->files.end(),
                     [&](const ManifestEntry& e) { return e.name == name; })) {
      throw FileReadError(fmt::format("{}: its manifest lists no {}", dir, name));
    }
  }
  for (const ManifestEntry& e : m->files) {
    const std::string path = (std::filesystem::path(dir) / e.name).string();
    std::error_code ec;
    const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
    if (ec) throw FileReadError(fmt::format("{}: listed in the manifest, but {}", path, ec.message()));
    if (bytes != e.bytes) {
      throw FileReadError(fmt::format("{}: {} bytes, but the manifest lists {}: changed after "
                                      "it was written",
                                      path, bytes, e.bytes));
    }
  }
  return std::move(*m);
}

const ManifestEntry& listed_trajectory(const OutputManifest& m, const std::string& dir) {
  for (const char* name : {"trajectory.npy", "trajectory.csv"}) {
    for (const ManifestEntry& e : m.files) {
      if (e.name == name) return e;
    }
  }
  throw FileReadError(fmt::format("{}: its manifest lists neither trajectory.npy nor "
                                  "trajectory.csv (a run with --trajectory none has no "
                                  "trajectory to read)",
                                  dir));
}

RunFiles read_run_dir(const std::string& run_dir) {
  const auto fail = [&](const std::string& why) {
    return FileReadError(fmt::format("{}: {}", run_dir, why));
  };
  const auto manifest = [&] { return manifest_of(run_dir); };
  const std::optional<OutputManifest> before = manifest();
  if (!before) throw fail(kNoManifest);
  const auto listed = [&](std::string_view name) -> const ManifestEntry* {
    for (const ManifestEntry& e : before->files) {
      if (e.name == name) return &e;
    }
    return nullptr;
  };
  // Read whole, then compared with the size the manifest lists (a file replaced since has
  // another size, or comes with another manifest, below).
  const auto read_listed = [&](const ManifestEntry& e, std::uint64_t max_bytes,
                               std::string_view what) {
    const std::string path = (std::filesystem::path(run_dir) / e.name).string();
    std::string bytes = read_text_file(path, max_bytes, what);
    if (bytes.size() != e.bytes) {
      throw FileReadError(fmt::format("{}: {} bytes, but the manifest lists {}: the run was "
                                      "changed after it was written",
                                      path, bytes.size(), e.bytes));
    }
    return std::pair{path, std::move(bytes)};
  };
  const ManifestEntry* scenario_entry = listed("scenario.yaml");
  if (scenario_entry == nullptr) {
    throw fail("its manifest lists no scenario.yaml: not the directory of a run");
  }
  const ManifestEntry& trajectory_entry = listed_trajectory(*before, run_dir);
  const auto [scenario_path, scenario_text] =
      read_listed(*scenario_entry, kMaxYamlFileBytes, "scenario file");
  RunFiles run{load_scenario(ScenarioSource{scenario_path, scenario_text, "scenario"}), {}, {}};
  const auto [trajectory_path, trajectory_bytes] =
      read_listed(trajectory_entry, kMaxTrajectoryFileBytes, "trajectory file");
  run.trajectory_path = trajectory_path;
  run.trajectory = trajectory_entry.name == "trajectory.npy"
                       ? parse_trajectory_npy(trajectory_bytes, trajectory_path)
                       : parse_trajectory_csv(trajectory_bytes, trajectory_path);
  const std::optional<OutputManifest> after = manifest();
  if (!after || after->commit != before->commit) {
    throw fail("was rewritten while it was read (another quadforce process wrote into it); "
               "read it again when that is done");
  }
  try {
    run.trajectory.check(run.scenario);
  } catch (const std::invalid_argument& e) {
    throw FileReadError(fmt::format("{}: {}", run.trajectory_path, e.what()));
  }
  return run;
}

}  // namespace quadforce::io
