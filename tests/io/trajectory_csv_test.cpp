// trajectory.csv: the fixed leading columns, one row per output sample with a field per column,
// and numbers in their shortest form that parses back to the exact double.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/trajectory_columns.hpp"
#include "quadforce/io/trajectory_csv.hpp"

namespace {

using namespace quadforce;

const char* const kStableColumns =
    "t,x,y,z,vx,vy,vz,roll,pitch,yaw,p,q,r,F_F,F_B,F_R,F_L,f_contact,f_measured,f_desired,z_ref,"
    "z_c,z_cmd,yaw_ref";

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::string::size_type start = 0;
  for (;;) {
    const auto comma = line.find(',', start);
    fields.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

/// Records every sample and forwards it to the CSV writer.
class Recorder final : public SampleSink {
 public:
  void on_sample(const Sample& s) override {
    samples.push_back(s);
    csv.on_sample(s);
  }
  std::vector<Sample> samples;
  io::TrajectoryCsv csv;
};

/// The values a row must hold, in header order.
std::vector<double> expected_row(const Sample& s) {
  const VehicleState& x = s.state;
  const ControllerOutput& c = s.control;
  const ReferencesAt& r = s.references;
  return {s.t_s,
          x.p_W_m.x(), x.p_W_m.y(), x.p_W_m.z(),
          x.v_W_m_s.x(), x.v_W_m_s.y(), x.v_W_m_s.z(),
          s.euler.roll_rad, s.euler.pitch_rad, s.euler.yaw_rad,
          x.w_B_rad_s.x(), x.w_B_rad_s.y(), x.w_B_rad_s.z(),
          x.rotor_thrust_N[kFront], x.rotor_thrust_N[kBack], x.rotor_thrust_N[kRight],
          x.rotor_thrust_N[kLeft],
          s.contact.normal_force_N, s.f_measured_N, r.force_N,
          r.z_m, c.z_c_m, c.z_cmd_m, r.yaw_rad,
          r.roll_rad, r.pitch_rad, s.contact.penetration_m,
          c.U[0], c.U[1], c.U[2], c.U[3],
          c.force_control_engaged ? 1.0 : 0.0};
}

/// Number of significant decimal digits of a number written in fixed or scientific notation.
int significant_digits(const std::string& text) {
  const std::string mantissa = text.substr(0, text.find_first_of("eE"));
  std::string digits;
  for (char ch : mantissa) {
    if (ch >= '0' && ch <= '9') digits += ch;
  }
  const auto first = digits.find_first_not_of('0');
  if (first == std::string::npos) return 1;  // zero
  const auto last = digits.find_last_not_of('0');
  return static_cast<int>(last - first + 1);
}

/// Digits of the shortest representation that round-trips (std::to_chars guarantees it).
int shortest_digits(double v) {
  char buf[64];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  return significant_digits(std::string(buf, r.ptr));
}

bool bitwise_equal(double a, double b) {
  std::uint64_t x = 0;
  std::uint64_t y = 0;
  std::memcpy(&x, &a, sizeof x);
  std::memcpy(&y, &b, sizeof y);
  return x == y;
}

/// A sample whose 31 number columns all hold `v` (force_control_engaged stays 0).
Sample filled_with(double v) {
  Sample s;
  s.t_s = v;
  s.state.p_W_m = Vec3::Constant(v);
  s.state.v_W_m_s = Vec3::Constant(v);
  s.euler = EulerZYX{v, v, v};
  s.state.w_B_rad_s = Vec3::Constant(v);
  s.state.rotor_thrust_N = Vec4::Constant(v);
  s.contact.normal_force_N = v;
  s.contact.penetration_m = v;
  s.f_measured_N = v;
  s.references.force_N = v;
  s.references.z_m = v;
  s.references.roll_rad = v;
  s.references.pitch_rad = v;
  s.references.yaw_rad = v;
  s.control.z_c_m = v;
  s.control.z_cmd_m = v;
  for (double& u : s.control.U) u = v;
  return s;
}

/// Values around every boundary of the writer's shortcuts (zeros, exact integers below 2^53)
/// and of fmt's notation (fixed from 1e-4 to below 1e16), and the extremes.
std::vector<double> edge_values() {
  constexpr double kTwo53 = 9007199254740992.0;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> v{0.0, -0.0, 1.0, -1.0, 5.0, 10.0, 100.0, 1e15, 1e15 + 1, kTwo53 - 1,
                        -(kTwo53 - 1), kTwo53, -kTwo53, kTwo53 + 2, 1e16, 1e16 + 2, 1e17, 1e21,
                        1e22, 1e23, 123456789.0, 4503599627370495.5, -4503599627370495.5, 0.5,
                        -2.5, 0.1, 1e-4, 9.999999999999999e-5, 1e-5, 1e-300, 5e-324, -5e-324,
                        std::numeric_limits<double>::min(), -std::numeric_limits<double>::min(),
                        std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
                        inf, -inf, std::numeric_limits<double>::quiet_NaN(),
                        9223372036854775807.0, -9223372036854775808.0, 1.8446744073709552e19};
  for (int e = -30; e <= 30; ++e) {
    const double p = std::pow(10.0, e);
    v.insert(v.end(), {p, -p, std::nextafter(p, 0.0), std::nextafter(p, inf)});
  }
  for (int e = 0; e <= 64; ++e) {
    const double p = std::ldexp(1.0, e);
    v.insert(v.end(), {p, -p, p - 1, p + 1, std::nextafter(p, 0.0), std::nextafter(p, inf)});
  }
  return v;
}

/// Random doubles of every magnitude, random exact integers of every size below 2^53 and
/// a little above, and random numbers of a typical trajectory's size.
std::vector<double> random_values(std::size_t n) {
  std::mt19937_64 rng(20261213);
  std::vector<double> v;
  for (std::size_t i = 0; i < n; ++i) {
    double bits_value = 0.0;
    do {
      const std::uint64_t bits = rng();
      std::memcpy(&bits_value, &bits, sizeof bits);
    } while (!std::isfinite(bits_value));
    v.push_back(bits_value);
    const int width = static_cast<int>(rng() % 56);  // up to 2^55
    const auto magnitude = static_cast<std::int64_t>(rng() >> (64 - std::max(width, 1)));
    v.push_back(static_cast<double>((rng() & 1) != 0 ? -magnitude : magnitude));
    v.push_back(std::uniform_real_distribution<double>(-20.0, 20.0)(rng));
  }
  return v;
}

/// Start close below the ceiling so that 1 s has contact, force control and a yaw ramp; sample
/// every 5 physics steps.
Scenario short_run() {
  return io::load_scenario(
      *io::builtin_source("paper-force"),
      {"duration=1", "output.dt=0.005", "initial.position=[0, 0, 4.99]",
       "initial.velocity=[0, 0, 0.1]", "references.z=5.01",
       "references.yaw={initial: 0, changes: [{time: 0.2, value: 0.5, ramp: 0.5}]}",
       "initial.attitude=[0.01, -0.02, 0.3]"});
}

class TrajectoryCsvTest : public testing::Test {
 protected:
  void SetUp() override {
    const Scenario s = short_run();
    const Simulator sim(s);
    PaperController commander(paper_controller_params(s));
    summary_ = sim.run(commander, &recorder_);
    dt_ = s.time.physics_dt_s;
  }

  Recorder recorder_;
  RunSummary summary_;
  double dt_ = 0.0;
};

TEST(TrajectoryCsvHeader, StartsWithTheStableColumns) {
  const std::string& header = io::trajectory_csv_header();
  ASSERT_GE(header.size(), std::strlen(kStableColumns));
  EXPECT_EQ(header.substr(0, std::strlen(kStableColumns)), kStableColumns);
  // The 24th column ends there: the next character ends the field.
  if (header.size() > std::strlen(kStableColumns)) {
    EXPECT_EQ(header[std::strlen(kStableColumns)], ',');
  }
  EXPECT_EQ(header.find('\n'), std::string::npos);
  EXPECT_EQ(header.find(' '), std::string::npos);
  // Column names are unique.
  std::vector<std::string> names = split(header);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end());
}

TEST(TrajectoryCsvHeader, IsTheFirstLineOfAnEmptyTrajectory) {
  const io::TrajectoryCsv csv;
  EXPECT_EQ(csv.text(), io::trajectory_csv_header() + "\n");
}

TEST_F(TrajectoryCsvTest, TheRunIsNotTrivial) {
  ASSERT_TRUE(summary_.contact_time_s.has_value());
  EXPECT_GT(summary_.max_tilt_rad, 0.0);
  ASSERT_FALSE(recorder_.samples.empty());
  EXPECT_TRUE(recorder_.samples.back().control.force_control_engaged);
}

TEST_F(TrajectoryCsvTest, OneRowPerSampleEachWithAFieldPerColumn) {
  const std::vector<std::string> lines = lines_of(recorder_.csv.text());
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0], io::trajectory_csv_header());
  const std::size_t columns = split(lines[0]).size();
  EXPECT_EQ(columns, 32u);
  ASSERT_EQ(lines.size(), recorder_.samples.size() + 1);
  EXPECT_EQ(recorder_.samples.size(), 201u);  // 0, 0.005, ..., 1 s
  for (std::size_t i = 1; i < lines.size(); ++i) {
    ASSERT_EQ(split(lines[i]).size(), columns) << "line " << i + 1 << ": " << lines[i];
  }
  EXPECT_EQ(recorder_.csv.text().back(), '\n');
  EXPECT_EQ(recorder_.csv.text().find('\r'), std::string::npos);
  EXPECT_EQ(recorder_.csv.text().find(' '), std::string::npos);
}

TEST_F(TrajectoryCsvTest, SampleTimesAreTicksOverTheTickRate) {
  // 1 / dt is a whole number of ticks per second: t_k = k / rate, the double nearest k dt.
  const double rate = std::round(1.0 / dt_);
  for (std::size_t i = 0; i < recorder_.samples.size(); ++i) {
    ASSERT_EQ(recorder_.samples[i].t_s, double(5 * i) / rate) << "sample " << i;
  }
}

TEST_F(TrajectoryCsvTest, NumbersParseBackExactlyInTheirShortestForm) {
  const std::vector<std::string> lines = lines_of(recorder_.csv.text());
  ASSERT_EQ(lines.size(), recorder_.samples.size() + 1);
  const std::vector<std::string> header = split(lines[0]);
  int checked = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> fields = split(lines[i]);
    const std::vector<double> expected = expected_row(recorder_.samples[i - 1]);
    ASSERT_EQ(fields.size(), expected.size());
    for (std::size_t j = 0; j < fields.size(); ++j) {
      const std::string& f = fields[j];
      double value = 0.0;
      const std::from_chars_result r = std::from_chars(f.data(), f.data() + f.size(), value);
      ASSERT_TRUE(r.ec == std::errc() && r.ptr == f.data() + f.size())
          << "line " << i + 1 << " column " << header[j] << ": not a number: '" << f << "'";
      ASSERT_TRUE(bitwise_equal(value, expected[j]))
          << "line " << i + 1 << " column " << header[j] << ": '" << f << "' reads as " << value
          << ", the sample holds " << expected[j];
      ASSERT_EQ(significant_digits(f), shortest_digits(value))
          << "line " << i + 1 << " column " << header[j] << ": '" << f << "' is not the shortest form";
      ++checked;
    }
  }
  EXPECT_EQ(checked, 201 * 32);
}

TEST(TrajectoryCsv, WritesSpecialValuesOfOneSample) {
  Sample s;
  s.t_s = 0.1 + 0.2;
  s.state.p_W_m = Vec3(-0.0, 1e-300, 1.0 / 3.0);
  s.state.rotor_thrust_N = Vec4(2.4525, 1e21, -5e-324, 123456789.0);
  s.control.force_control_engaged = true;
  io::TrajectoryCsv csv;
  csv.on_sample(s);
  const std::vector<std::string> lines = lines_of(csv.text());
  ASSERT_EQ(lines.size(), 2u);
  const std::vector<std::string> f = split(lines[1]);
  ASSERT_EQ(f.size(), split(lines[0]).size());
  EXPECT_EQ(f[0], "0.30000000000000004");
  EXPECT_EQ(f[1], "-0");
  EXPECT_EQ(f[2], "1e-300");
  EXPECT_EQ(f[3], "0.3333333333333333");
  EXPECT_EQ(f[13], "2.4525");
  EXPECT_EQ(f[14], "1e+21");
  EXPECT_EQ(f[15], "-5e-324");
  EXPECT_EQ(f[16], "123456789");
  EXPECT_EQ(f.back(), "1");
}

TEST(TrajectoryCsv, EveryFieldIsWhatFmtWritesForTheDouble) {
  // The writer's shortcuts (zeros, exact integers) change no byte: each field equals fmt's
  // "{}" of the value, which is the shortest text that reads back to the same double.
  std::vector<double> values = edge_values();
  const std::vector<double> random = random_values(3000);
  values.insert(values.end(), random.begin(), random.end());
  io::TrajectoryCsv csv;
  for (double v : values) csv.on_sample(filled_with(v));
  const std::vector<std::string> lines = lines_of(csv.text());
  ASSERT_EQ(lines.size(), values.size() + 1);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const std::string expected = fmt::format("{}", values[i]);
    const std::vector<std::string> f = split(lines[i + 1]);
    ASSERT_EQ(f.size(), 32u);
    for (std::size_t j = 0; j + 1 < f.size(); ++j) {
      ASSERT_EQ(f[j], expected) << "value " << i << " column " << j;
    }
    ASSERT_EQ(f.back(), "0");
    ASSERT_LE(expected.size(), io::TrajectoryCsv::kMaxFieldBytes) << expected;
  }
}

TEST(TrajectoryCsv, TheLongestRowsFit) {
  // 24 characters each, the most that "{}" writes for a double, in every column.
  io::TrajectoryCsv csv(1);
  for (double v : {-2.2250738585072014e-308, -1.7976931348623157e+308, -0.00012345678901234567,
                   -1.2345678901234567e-100}) {
    csv.on_sample(filled_with(v));
  }
  const std::vector<std::string> lines = lines_of(csv.text());
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(split(lines[1])[0], "-2.2250738585072014e-308");
  EXPECT_EQ(split(lines[1])[0].size(), io::TrajectoryCsv::kMaxFieldBytes);
  EXPECT_EQ(split(lines[3])[0], "-0.00012345678901234567");
  for (std::size_t i = 1; i < lines.size(); ++i) EXPECT_EQ(split(lines[i]).size(), 32u);
}

TEST_F(TrajectoryCsvTest, SizingTheWriterForTheRunChangesNoByte) {
  const Scenario s = short_run();
  const Simulator sim(s);
  for (std::size_t expected : {std::size_t{0}, std::size_t{1}, io::trajectory_samples(sim.ticks()),
                               std::size_t{100000}}) {
    SCOPED_TRACE(expected);
    PaperController commander(paper_controller_params(s));
    io::TrajectoryCsv csv(expected);
    sim.run(commander, &csv);
    EXPECT_TRUE(csv.text() == recorder_.csv.text());
    EXPECT_EQ(csv.view().size(), csv.size_bytes());
  }
}

}  // namespace
