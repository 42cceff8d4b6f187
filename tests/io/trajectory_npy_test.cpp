// trajectory.npy and the column table it shares with trajectory.csv: the header as the NumPy
// format 1.0 spec lays it out (magic, version, length, 64-byte aligned data, the dict with one
// '<f8' field per CSV column and the shape), and data that equals the CSV's numbers bit for bit.
#include <gtest/gtest.h>

#include "support/trajectory_files.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/trajectory_columns.hpp"
#include "quadforce/io/trajectory_csv.hpp"
#include "quadforce/io/trajectory_npy.hpp"

namespace {

using namespace quadforce;
using testing_support::bits_of;
using testing_support::NpyFile;
using testing_support::parse_csv;
using testing_support::parse_npy;
using testing_support::split_fields;

/// Every sample into both writers, each sized for the run as `quadforce run` sizes it.
class BothWriters final : public SampleSink {
 public:
  explicit BothWriters(std::size_t expected) : csv(expected), npy(expected) {}
  void on_sample(const Sample& s) override {
    csv.on_sample(s);
    npy.on_sample(s);
    ++samples;
  }
  io::TrajectoryCsv csv;
  io::TrajectoryNpy npy;
  std::size_t samples = 0;
};

/// The header checks every file must pass: those of the spec, and the CSV's columns.
void expect_valid_header(const NpyFile& f, std::size_t rows) {
  EXPECT_EQ(f.error, "");
  EXPECT_EQ(f.major, 1);
  EXPECT_EQ(f.minor, 0);
  EXPECT_EQ(f.data_offset() % 64, 0u) << "the data must start 64-byte aligned";
  EXPECT_EQ(f.names, split_fields(io::trajectory_csv_header()));
  EXPECT_EQ(f.types, std::vector<std::string>(f.names.size(), "<f8"));
  EXPECT_FALSE(f.fortran_order);
  ASSERT_TRUE(f.rows.has_value());
  EXPECT_EQ(*f.rows, rows);
  EXPECT_EQ(f.data.size(), rows * f.names.size() * 8);
}

class TrajectoryNpyTest : public testing::Test {
 protected:
  void SetUp() override {
    // As trajectory_csv_test: 1 s with contact, force control, a yaw ramp and a tilt; one
    // sample every 5 physics steps.
    const Scenario s = io::load_scenario(
        *io::builtin_source("paper-force"),
        {"duration=1", "output.dt=0.005", "initial.position=[0, 0, 4.99]",
         "initial.velocity=[0, 0, 0.1]", "references.z=5.01",
         "references.yaw={initial: 0, changes: [{time: 0.2, value: 0.5, ramp: 0.5}]}",
         "initial.attitude=[0.01, -0.02, 0.3]"});
    const Simulator sim(s);
    PaperController commander(paper_controller_params(s));
    expected_ = io::trajectory_samples(sim.ticks());
    writers_ = std::make_unique<BothWriters>(expected_);
    summary_ = sim.run(commander, writers_.get());
  }

  std::size_t expected_ = 0;
  std::unique_ptr<BothWriters> writers_;
  RunSummary summary_;
};

TEST(TrajectoryColumns, OneTableNamesTheCsvHeader) {
  EXPECT_EQ(io::kTrajectoryColumnCount, 32u);
  std::set<std::string_view> names;
  std::string joined;
  for (const io::TrajectoryColumn& c : io::kTrajectoryColumns) {
    EXPECT_TRUE(names.insert(c.name).second) << "duplicate column " << c.name;
    ASSERT_FALSE(c.name.empty());
    // Plain identifiers: valid as a CSV field, a Python string in the .npy header, a pandas name.
    for (char ch : c.name) EXPECT_TRUE(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_') << c.name;
    EXPECT_NE(c.value, nullptr);
    if (!joined.empty()) joined += ',';
    joined += c.name;
  }
  EXPECT_EQ(io::trajectory_csv_header(), joined);
  EXPECT_EQ(io::trajectory_column_names(","), joined);
}

TEST(TrajectoryColumns, SamplesOfAPlanCountTheOutputTicks) {
  // Rows at ticks 0, output_every, ... up to the last tick: floor(N / output_every) + 1.
  EXPECT_EQ(io::trajectory_samples(TickPlan{30000, 1, 1}), 30001u);
  EXPECT_EQ(io::trajectory_samples(TickPlan{1000, 1, 5}), 201u);
  EXPECT_EQ(io::trajectory_samples(TickPlan{1000, 1, 3}), 334u);
  EXPECT_EQ(io::trajectory_samples(TickPlan{0, 1, 1}), 1u);
  // And what the simulator really samples, when output.dt does not divide the duration.
  const Scenario s = io::load_scenario(*io::builtin_source("paper-force"),
                                       {"duration=0.1", "output.dt=0.003"});
  const Simulator sim(s);
  PaperController commander(paper_controller_params(s));
  BothWriters counter(0);
  sim.run(commander, &counter);
  EXPECT_EQ(counter.samples, io::trajectory_samples(sim.ticks()));
  EXPECT_EQ(counter.samples, 34u);  // ticks 0, 3, ..., 99
}

TEST_F(TrajectoryNpyTest, TheSinkIsSizedForTheRun) {
  EXPECT_EQ(writers_->samples, 201u);
  EXPECT_EQ(expected_, writers_->samples);
  EXPECT_EQ(writers_->npy.rows(), writers_->samples);
  EXPECT_TRUE(summary_.contact_time_s.has_value());
}

TEST_F(TrajectoryNpyTest, HeaderFollowsTheSpecAndNamesTheCsvColumns) {
  const std::string bytes(writers_->npy.file());
  ASSERT_GE(bytes.size(), 10u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const NpyFile f = parse_npy(bytes);
  expect_valid_header(f, 201);
  EXPECT_EQ(bytes.size(), writers_->npy.size_bytes());
  EXPECT_EQ(f.data, std::string(writers_->npy.data()));
  // The header is the one numpy.save writes: its dict, with room for a 21-digit shape.
  EXPECT_EQ(f.dict.rfind("{'descr': [('t', '<f8'), ('x', '<f8'), ", 0), 0u);
  EXPECT_NE(f.dict.find("('force_control_engaged', '<f8')], 'fortran_order': False, "
                        "'shape': (201,), }"),
            std::string::npos);
  EXPECT_EQ(bytes.substr(10 + f.dict.size(), 18), std::string(18, ' '));
  EXPECT_EQ(bytes[f.data_offset() - 1], '\n');
}

TEST(TrajectoryNpyHeader, HasOneLengthForEveryRowCount) {
  const std::size_t length = io::trajectory_npy_header(0).size();
  EXPECT_EQ(length % 64, 0u);
  for (std::size_t rows : {std::size_t{0}, std::size_t{1}, std::size_t{201}, std::size_t{30001},
                           std::size_t{123456789012}, std::numeric_limits<std::size_t>::max()}) {
    SCOPED_TRACE(rows);
    const std::string header = io::trajectory_npy_header(rows);
    EXPECT_EQ(header.size(), length);
    const NpyFile f = parse_npy(header);  // the header alone: no data
    EXPECT_EQ(f.error, "");
    EXPECT_EQ(f.data_offset(), length);
    EXPECT_EQ(f.names.size(), 32u);
    EXPECT_EQ(f.rows, rows);
  }
}

TEST(TrajectoryNpyHeader, AnEmptyTrajectoryHasShapeZero) {
  io::TrajectoryNpy npy;
  const NpyFile f = parse_npy(std::string(npy.file()));
  expect_valid_header(f, 0);
  EXPECT_TRUE(f.data.empty());
}

TEST_F(TrajectoryNpyTest, DataEqualsTheCsvBitForBit) {
  const testing_support::CsvTable csv = parse_csv(writers_->csv.text());
  ASSERT_EQ(csv.error, "");
  const NpyFile npy = parse_npy(std::string(writers_->npy.file()));
  ASSERT_EQ(npy.error, "");
  ASSERT_EQ(csv.names, npy.names);
  ASSERT_EQ(csv.rows.size(), *npy.rows);
  ASSERT_EQ(csv.rows.size(), 201u);
  int checked = 0;
  bool engaged_seen = false;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    for (std::size_t j = 0; j < csv.names.size(); ++j) {
      const double from_npy = npy.value(i, j);
      ASSERT_EQ(bits_of(from_npy), bits_of(csv.rows[i][j]))
          << "row " << i << " column " << csv.names[j] << ": npy " << from_npy << ", csv "
          << csv.rows[i][j];
      ++checked;
    }
    const double engaged = npy.value(i, csv.names.size() - 1);
    EXPECT_TRUE(engaged == 0.0 || engaged == 1.0);
    engaged_seen |= engaged == 1.0;
  }
  EXPECT_EQ(checked, 201 * 32);
  EXPECT_TRUE(engaged_seen);
}

TEST(TrajectoryNpy, KeepsEveryBitOfSpecialValues) {
  Sample s;
  s.t_s = 0.1 + 0.2;
  s.state.p_W_m = Vec3(-0.0, 1e-300, 1.0 / 3.0);
  s.state.rotor_thrust_N = Vec4(std::numeric_limits<double>::denorm_min(), 1e21,
                                -std::numeric_limits<double>::max(), 123456789.0);
  s.control.force_control_engaged = true;
  io::TrajectoryNpy npy;
  npy.on_sample(s);
  npy.on_sample(Sample{});
  const NpyFile f = parse_npy(std::string(npy.file()));
  expect_valid_header(f, 2);
  EXPECT_EQ(bits_of(f.value(0, 0)), bits_of(0.1 + 0.2));
  EXPECT_EQ(bits_of(f.value(0, 1)), bits_of(-0.0));
  EXPECT_EQ(f.value(0, 2), 1e-300);
  EXPECT_EQ(f.value(0, 3), 1.0 / 3.0);
  EXPECT_EQ(f.value(0, 13), std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(f.value(0, 15), -std::numeric_limits<double>::max());
  EXPECT_EQ(f.value(0, 31), 1.0);  // force_control_engaged
  EXPECT_EQ(f.value(1, 31), 0.0);
  // Raw little-endian bytes: 1.0 is 00 00 00 00 00 00 f0 3f.
  EXPECT_EQ(f.data.substr(31 * 8, 8), std::string("\0\0\0\0\0\0\xf0\x3f", 8));
}

TEST(TrajectoryNpy, GrowsPastItsReservation) {
  io::TrajectoryNpy small(1);
  io::TrajectoryNpy sized(1000);
  Sample s;
  for (int i = 0; i < 1000; ++i) {
    s.t_s = 0.001 * i;
    small.on_sample(s);
    sized.on_sample(s);
  }
  EXPECT_EQ(small.file(), sized.file());
  expect_valid_header(parse_npy(std::string(small.file())), 1000);
  // file() can be asked again, after more rows: the header follows.
  small.on_sample(s);
  expect_valid_header(parse_npy(std::string(small.file())), 1001);
}

}  // namespace
