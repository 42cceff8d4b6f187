// A run's MCAP (io/run_mcap.hpp): the trajectory readers' strict errors, the message counts a
// trajectory of known length and rate gives, and the refusal of times that do not increase.
#include <gtest/gtest.h>

#include "support/command_fixture.hpp"

#include <cmath>
#include <cstring>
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

TEST(RunMcap, DrawsEverySurfaceAndItsForce) {
  // The wall and the ground of wall-press, each a cube and a force arrow entity in /scene.
  const Scenario s = io::load_scenario(io::resolve_scenario_source("wall-press"));
  io::TrajectoryTable t;
  t.set_layout(io::trajectory_layout(s));
  t.rows = 2;
  t.values.assign(2 * t.columns(), 0.0);
  t.values[t.columns() + io::TrajectoryTable::column("t")] = 0.001;
  t.values[t.columns() + t.find("f_t_z").value()] = 0.5;  // friction alone on the wall
  const io::RunMcap m = io::run_to_mcap(s, t, "test");
  ASSERT_EQ(m.scene_messages, 2u);
  for (const char* id : {R"("id":"surface")", R"("id":"planes[0]")", R"("id":"contact_force")",
                         R"("id":"contact_force_planes[0]")"}) {
    EXPECT_NE(m.bytes.find(id), std::string::npos) << id;
  }
  // The friction's arrow: 0.05 m/N x 0.5 N, its head a quarter of it.
  EXPECT_NE(m.bytes.find(R"("head_length":0.00625)"), std::string::npos);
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
                .find("expected a header that quadforce writes"),
            std::string::npos);
  write_file(path, io::trajectory_npy_header(1) + row);
  EXPECT_EQ(io::read_trajectory_npy(path).rows, 1u);
}

TEST_F(RunMcapFiles, ReadersRefuseNumbersNoRunWritesInEverySpelling) {
  // from_chars reads each of these as a double; none is a number a run writes.
  std::string row;
  for (std::size_t c = 0; c < io::kTrajectoryColumnCount; ++c) row += c == 0 ? "0" : ",0";
  for (const char* text : {"nan", "NaN", "nan(123)", "inf", "-inf", "Infinity", "-Infinity"}) {
    SCOPED_TRACE(text);
    std::string bad = row;
    bad.replace(6, 1, text);  // column 4, z
    EXPECT_NE(error_of([&] {
                io::parse_trajectory_csv(io::trajectory_csv_header() + "\n" + bad + "\n", "f.csv");
              }).find(std::string("f.csv:2: column 4 (z) is ") + text + ", expected a finite number"),
              std::string::npos);
  }
  std::string npy = io::trajectory_npy_header(2) + std::string(2 * io::TrajectoryNpy::kRowBytes, '\0');
  const double nan = std::nan("1");
  std::memcpy(npy.data() + io::trajectory_npy_header(2).size() + io::TrajectoryNpy::kRowBytes + 3 * 8,
              &nan, 8);
  EXPECT_NE(error_of([&] { io::parse_trajectory_npy(npy, "f.npy"); })
                .find("f.npy: row 2, column 4 (z) is nan, expected a finite number"),
            std::string::npos);
}

TEST_F(RunMcapFiles, ATableIsCheckedAgainstItsScenario) {
  // Times after the run's end (its duration plus half a physics step), and magnitudes beyond
  // 1e15, which no run inside its envelope writes and float32 or the log's nanoseconds would
  // not hold: refused before any conversion.
  const Scenario s = io::load_scenario(io::resolve_scenario_source("paper-force"), {"duration=1"});
  io::TrajectoryTable t;
  t.rows = 2;
  t.values.assign(2 * io::kTrajectoryColumnCount, 0.0);
  const std::size_t c_t = io::TrajectoryTable::column("t");
  t.values[io::kTrajectoryColumnCount + c_t] = 1.0 + 0.0004;  // within half of the 1 ms step
  EXPECT_NO_THROW(t.check(s));
  t.values[io::kTrajectoryColumnCount + c_t] = 1.0006;
  EXPECT_NE(error_of([&] { t.check(s); })
                .find("trajectory row 2: t = 1.0006 s is after the end of the run (duration 1 s)"),
            std::string::npos);
  t.values[io::kTrajectoryColumnCount + c_t] = 1e300;  // its nanoseconds overflow 64 bits
  EXPECT_THROW(io::run_to_mcap(s, t, "test"), std::invalid_argument);
  t.values[io::kTrajectoryColumnCount + c_t] = 0.5;
  t.values[io::TrajectoryTable::column("f_contact")] = 2e15;
  EXPECT_NE(error_of([&] { t.check(s); })
                .find("trajectory row 1: f_contact is 2000000000000000, expected a finite number "
                      "of magnitude at most 1e+15"),
            std::string::npos);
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
