// A run's MCAP (io/run_mcap.hpp): the trajectory readers' strict errors, the message counts a
// trajectory of known length and rate gives, and the refusal of times that do not increase.
#include <gtest/gtest.h>

#include "support/command_fixture.hpp"

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/files.hpp"
#include "quadforce/io/mcap_writer.hpp"
#include "quadforce/io/run_mcap.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/trajectory_columns.hpp"
#include "quadforce/io/trajectory_csv.hpp"
#include "quadforce/io/trajectory_npy.hpp"

namespace {

using namespace quadforce;
using testing_support::TempDirTest;
using testing_support::write_file;
namespace fs = std::filesystem;

/// `rows` samples 1 ms apart, every other column 0 (no contact, no thrust).
io::TrajectoryTable synthetic(std::size_t rows) {
  io::TrajectoryTable t;
  t.rows = rows;
  t.values.assign(rows * io::kTrajectoryColumnCount, 0.0);
  for (std::size_t r = 0; r < rows; ++r) {
    t.values[r * io::kTrajectoryColumnCount + io::TrajectoryTable::column("t")] =
        static_cast<double>(r) / 1000.0;
  }
  return t;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(RunMcap, CountsFollowTheSampleAndSceneRates) {
  const Scenario s = io::load_scenario(io::resolve_scenario_source("paper-force"));
  // 0.1 s at 1 kHz: 101 samples, each a /tf and a /signals message; /vehicle and /scene every
  // kSceneInterval_s = 20 ms: t = 0, 20, ..., 100 ms, 0.1 / 0.02 + 1 = 6 of each.
  const io::RunMcap m = io::run_to_mcap(s, synthetic(101), "test");
  EXPECT_EQ(m.tf_messages, 101u);
  EXPECT_EQ(m.signal_messages, 101u);
  EXPECT_EQ(m.vehicle_messages, 6u);
  EXPECT_EQ(m.scene_messages, 6u);
  EXPECT_EQ(std::string_view(m.bytes).substr(0, 8), io::kMcapMagic);
}

TEST(RunMcap, RefusesAnEmptyTrajectoryAndTimesThatDoNotIncrease) {
  const Scenario s = io::load_scenario(io::resolve_scenario_source("paper-force"));
  EXPECT_THROW(io::run_to_mcap(s, synthetic(0), "test"), std::invalid_argument);
  io::TrajectoryTable t = synthetic(3);
  t.values[2 * io::kTrajectoryColumnCount] = 0.001;  // row 3 at the time of row 2
  EXPECT_NE(error_of([&] { io::run_to_mcap(s, t, "test"); })
                .find("trajectory row 3: expected t >= 0 s and increasing"),
            std::string::npos);
}

class RunMcapFiles : public TempDirTest {};

TEST_F(RunMcapFiles, CsvReaderNamesTheFileLineAndColumn) {
  const std::string path = (dir_ / "trajectory.csv").string();
  write_file(path, "t,x\n0,0\n");
  EXPECT_NE(error_of([&] { io::read_trajectory_csv(path); }).find(path + ":1: expected the header row t,x,y,z"),
            std::string::npos);
  std::string row;
  for (std::size_t c = 0; c < io::kTrajectoryColumnCount; ++c) row += c == 0 ? "0" : ",0";
  std::string bad = row;
  bad[6] = 'z';  // column 4 ("z") is not a number
  write_file(path, io::trajectory_csv_header() + "\n" + row + "\n" + bad + "\n");
  EXPECT_NE(error_of([&] { io::read_trajectory_csv(path); })
                .find(path + ":3: expected 32 comma-separated numbers (column 4, z, is not one)"),
            std::string::npos);
  write_file(path, io::trajectory_csv_header() + "\n" + row + "\n" + row + "\n");
  const io::TrajectoryTable t = io::read_trajectory_csv(path);
  EXPECT_EQ(t.rows, 2u);
  EXPECT_EQ(t.values.size(), 2 * io::kTrajectoryColumnCount);
}

TEST_F(RunMcapFiles, NpyReaderRefusesAPartialRowAndAWrongShape) {
  const std::string path = (dir_ / "trajectory.npy").string();
  const std::string row(io::TrajectoryNpy::kRowBytes, '\0');
  write_file(path, io::trajectory_npy_header(1) + row + "x");
  EXPECT_NE(error_of([&] { io::read_trajectory_npy(path); })
                .find("expected whole rows of 256 bytes after the header, found 257 bytes"),
            std::string::npos);
  // A header for 2 rows over 1 row of data (a truncated file).
  write_file(path, io::trajectory_npy_header(2) + row);
  EXPECT_NE(error_of([&] { io::read_trajectory_npy(path); })
                .find("expected the header quadforce writes for 1 rows"),
            std::string::npos);
  write_file(path, io::trajectory_npy_header(1) + row);
  EXPECT_EQ(io::read_trajectory_npy(path).rows, 1u);
}

TEST_F(RunMcapFiles, RunDirectoryWithoutAManifestOrATrajectoryIsNamed) {
  const Scenario s = io::load_scenario(io::resolve_scenario_source("paper-force"));
  // A directory of files that no manifest vouches for is not read: refused as such, before
  // its files are looked at.
  write_file(dir_ / "scenario.yaml", io::scenario_to_yaml(s));
  EXPECT_NE(error_of([&] { io::run_dir_to_mcap(dir_.string(), "test"); })
                .find(dir_.string() + ": no .quadforce-manifest.json: not a complete output"),
            std::string::npos);
  EXPECT_NE(error_of([&] { io::run_dir_to_mcap((dir_ / "nope").string(), "test"); })
                .find("nope: no .quadforce-manifest.json"),
            std::string::npos);
  // Listed, without a trajectory (a run with --trajectory none).
  fs::remove(dir_ / "scenario.yaml");
  io::write_output_files(dir_.string(), {{"scenario.yaml", io::scenario_to_yaml(s)}});
  EXPECT_NE(error_of([&] { io::run_dir_to_mcap(dir_.string(), "test"); })
                .find("its manifest lists neither trajectory.npy nor trajectory.csv"),
            std::string::npos);
}

}  // namespace
