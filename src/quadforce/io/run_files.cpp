// A run directory read back (run_files.hpp).
#include "quadforce/io/run_files.hpp"

#include <fmt/format.h>

#include <bit>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "quadforce/io/files.hpp"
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

double TrajectoryTable::at(std::size_t row, std::size_t col) const {
  return values[row * kTrajectoryColumnCount + col];
}

void TrajectoryTable::check_times() const {
  if (rows == 0) throw std::invalid_argument("the trajectory has no samples");
  const std::size_t c_t = column("t");
  double previous_t = -1.0;
  for (std::size_t r = 0; r < rows; ++r) {
    const double t = at(r, c_t);
    if (!(t >= 0.0) || !(t > previous_t)) {
      throw std::invalid_argument(fmt::format(
          "trajectory row {}: expected t >= 0 s and increasing, found {} after {}", r + 1, t,
          previous_t));
    }
    previous_t = t;
  }
}

TrajectoryTable trajectory_table(std::string_view data) {
  if (data.size() % TrajectoryNpy::kRowBytes != 0) {
    throw std::invalid_argument(fmt::format("expected whole rows of {} bytes, found {} bytes",
                                            TrajectoryNpy::kRowBytes, data.size()));
  }
  TrajectoryTable t;
  t.rows = data.size() / TrajectoryNpy::kRowBytes;
  t.values.resize(t.rows * kTrajectoryColumnCount);
  // Little-endian float64 on disk; this program only builds for little-endian hosts (the
  // writer, trajectory_npy.cpp, stores the doubles' bytes the same way).
  static_assert(std::endian::native == std::endian::little);
  if (!data.empty()) std::memcpy(t.values.data(), data.data(), data.size());
  return t;
}

TrajectoryTable read_trajectory_npy(const std::string& path) {
  const std::string bytes = read_text_file(path, kMaxTrajectoryFileBytes, "trajectory file");
  const std::size_t header_bytes = trajectory_npy_header(0).size();  // the same for every shape
  const auto fail = [&](const std::string& why) -> FileReadError {
    return FileReadError(fmt::format("{}: {}", path, why));
  };
  if (bytes.size() < header_bytes) {
    throw fail(fmt::format("expected a .npy header of {} bytes, the file has {}", header_bytes,
                           bytes.size()));
  }
  const std::size_t data_bytes = bytes.size() - header_bytes;
  if (data_bytes % TrajectoryNpy::kRowBytes != 0) {
    throw fail(fmt::format("expected whole rows of {} bytes after the header, found {} bytes",
                           TrajectoryNpy::kRowBytes, data_bytes));
  }
  const std::size_t rows = data_bytes / TrajectoryNpy::kRowBytes;
  if (std::string_view(bytes).substr(0, header_bytes) != trajectory_npy_header(rows)) {
    throw fail(fmt::format("expected the header quadforce writes for {} rows of the {} columns "
                           "of docs/outputs.md ('<f8' each, in order)",
                           rows, kTrajectoryColumnCount));
  }
  return trajectory_table(std::string_view(bytes).substr(header_bytes));
}

TrajectoryTable read_trajectory_csv(const std::string& path) {
  const std::string text = read_text_file(path, kMaxTrajectoryFileBytes, "trajectory file");
  std::string_view rest(text);
  std::size_t line_no = 0;
  const auto next_line = [&]() -> std::string_view {
    const std::size_t nl = rest.find('\n');
    const std::string_view line = rest.substr(0, nl);
    rest = nl == std::string_view::npos ? std::string_view() : rest.substr(nl + 1);
    ++line_no;
    return line;
  };
  if (next_line() != trajectory_csv_header()) {
    throw FileReadError(fmt::format("{}:1: expected the header row {}", path,
                                    trajectory_csv_header()));
  }
  TrajectoryTable t;
  while (!rest.empty()) {
    const std::string_view line = next_line();
    const char* p = line.data();
    const char* end = line.data() + line.size();
    for (std::size_t c = 0; c < kTrajectoryColumnCount; ++c) {
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(p, end, v);
      const bool last = c + 1 == kTrajectoryColumnCount;
      if (ec != std::errc() || (last ? ptr != end : (ptr == end || *ptr != ','))) {
        throw FileReadError(fmt::format("{}:{}: expected {} comma-separated numbers (column {}, "
                                        "{}, is not one)",
                                        path, line_no, kTrajectoryColumnCount, c + 1,
                                        kTrajectoryColumns[c].name));
      }
      t.values.push_back(v);
      p = last ? ptr : ptr + 1;
    }
    ++t.rows;
  }
  return t;
}

RunFiles read_run_dir(const std::string& run_dir) {
  const std::filesystem::path dir(run_dir);
  RunFiles run{load_scenario(read_scenario_file((dir / "scenario.yaml").string())), {}, {}};
  const std::filesystem::path npy = dir / "trajectory.npy";
  const std::filesystem::path csv = dir / "trajectory.csv";
  if (std::filesystem::exists(npy)) {
    run.trajectory_path = npy.string();
    run.trajectory = read_trajectory_npy(run.trajectory_path);
  } else if (std::filesystem::exists(csv)) {
    run.trajectory_path = csv.string();
    run.trajectory = read_trajectory_csv(run.trajectory_path);
  } else {
    throw FileReadError(fmt::format("{}: expected trajectory.npy or trajectory.csv in the run "
                                    "directory (a run with --trajectory none has neither)",
                                    run_dir));
  }
  try {
    run.trajectory.check_times();
  } catch (const std::invalid_argument& e) {
    throw FileReadError(fmt::format("{}: {}", run.trajectory_path, e.what()));
  }
  return run;
}

}  // namespace quadforce::io
