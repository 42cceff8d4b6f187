// The viewer page (view/run_view.hpp): the run's JSON inside the page carries the trajectory's
// doubles exactly (replay, float64) and as floats (plots), at the rows the replay rate picks;
// text from the scenario cannot end the page's <script> early; bad input is refused.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/run_scene.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/trajectory_columns.hpp"
#include "quadforce/view/run_view.hpp"

namespace {

using namespace quadforce;
using nlohmann::json;

/// `rows` samples 1 ms apart with distinct values: x = 0.1 t + 1/3, roll, pitch, yaw moving.
io::TrajectoryTable synthetic(std::size_t rows) {
  io::TrajectoryTable t;
  t.rows = rows;
  t.values.assign(rows * io::kTrajectoryColumnCount, 0.0);
  const auto set = [&](std::size_t r, const char* c, double v) {
    t.values[r * io::kTrajectoryColumnCount + io::TrajectoryTable::column(c)] = v;
  };
  for (std::size_t r = 0; r < rows; ++r) {
    const double time = static_cast<double>(r) / 1000.0;
    set(r, "t", time);
    set(r, "x", 0.1 * time + 1.0 / 3.0);
    set(r, "z", 5.0 - std::exp(-time));
    set(r, "roll", 0.01 * std::sin(time));
    set(r, "pitch", -0.02 * time);
    set(r, "yaw", 1.5 * time);
    set(r, "f_contact", r % 3 == 0 ? 0.0 : 4.0 + 0.1 * time);
  }
  return t;
}

Scenario paper_force() { return io::load_scenario(io::resolve_scenario_source("paper-force")); }

/// The run JSON of a page.
json run_of(const std::string& html) {
  const std::string open = R"(<script id="quadforce-run" type="application/json">)";
  const std::size_t begin = html.find(open);
  EXPECT_NE(begin, std::string::npos);
  const std::size_t end = html.find("</script>", begin);
  return json::parse(html.substr(begin + open.size(), end - begin - open.size()));
}

std::vector<unsigned char> base64_decoded(const std::string& text) {
  const std::string alphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  EXPECT_EQ(text.size() % 4, 0u);
  std::vector<unsigned char> out;
  unsigned bits = 0;
  int count = 0;
  for (char c : text) {
    if (c == '=') break;
    const std::size_t v = alphabet.find(c);
    EXPECT_NE(v, std::string::npos) << "not base64: " << c;
    bits = (bits << 6) | static_cast<unsigned>(v);
    count += 6;
    if (count >= 8) {
      count -= 8;
      out.push_back(static_cast<unsigned char>((bits >> count) & 0xFF));
    }
  }
  return out;
}

template <typename Float>
std::vector<Float> channel(const json& table, const std::string& name) {
  const std::vector<unsigned char> bytes = base64_decoded(table["channels"][name].get<std::string>());
  EXPECT_EQ(bytes.size() % sizeof(Float), 0u);
  std::vector<Float> values(bytes.size() / sizeof(Float));
  std::memcpy(values.data(), bytes.data(), bytes.size());
  return values;
}

TEST(RunView, ReplayHoldsTheTrajectorysDoublesAtTheReplayRate) {
  const io::TrajectoryTable tr = synthetic(1001);  // 1 s at 1 kHz
  const view::RunView page = view::run_to_view(paper_force(), tr, {250.0}, "test");
  const json run = run_of(page.html);
  EXPECT_EQ(run["format"], "quadforce-view/2");
  EXPECT_EQ(run["scenario"], "paper-force");
  EXPECT_DOUBLE_EQ(run["duration_s"].get<double>(), 1.0);
  // 250 Hz of 1 kHz samples: every 4th row, 0 ... 1000.
  ASSERT_EQ(page.replay_rows, 251u);
  ASSERT_EQ(run["replay"]["rows"], 251);
  const std::vector<double> t = channel<double>(run["replay"], "t");
  const std::vector<double> x = channel<double>(run["replay"], "x");
  const std::vector<double> qz = channel<double>(run["replay"], "qz");
  const std::vector<double> qw = channel<double>(run["replay"], "qw");
  ASSERT_EQ(t.size(), 251u);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const std::size_t row = 4 * i;
    EXPECT_EQ(t[i], tr.at(row, io::TrajectoryTable::column("t")));
    EXPECT_EQ(x[i], tr.at(row, io::TrajectoryTable::column("x")));  // bit for bit
    const Quat q = io::row_pose(tr, row).q_WB;
    EXPECT_EQ(qz[i], q.z());
    EXPECT_EQ(qw[i], q.w());
  }
  // The plots: every sample, as floats.
  ASSERT_EQ(page.plot_rows, 1001u);
  const std::vector<float> z = channel<float>(run["plots"], "z");
  ASSERT_EQ(z.size(), 1001u);
  for (std::size_t r = 0; r < z.size(); ++r) {
    EXPECT_EQ(z[r], static_cast<float>(tr.at(r, io::TrajectoryTable::column("z"))));
  }
}

TEST(RunView, ReplayKeepsTheFirstAndLastSampleAndEveryOneAboveTheSampleRate) {
  const Scenario s = paper_force();
  // 1 Hz: 1001 rows (1 ms apart) give t = 0 and 1 s; 1003 rows t = 0, 1 s and the last, 1.002 s.
  EXPECT_EQ(view::run_to_view(s, synthetic(1001), {1.0}, "test").replay_rows, 2u);
  EXPECT_EQ(view::run_to_view(s, synthetic(1003), {1.0}, "test").replay_rows, 3u);
  EXPECT_EQ(view::run_to_view(s, synthetic(1001), {5000.0}, "test").replay_rows, 1001u);
  // One, two and three rows: base64 with two, one and no padding characters, all decoded.
  for (std::size_t rows : {1u, 2u, 3u}) {
    const json run = run_of(view::run_to_view(s, synthetic(rows), {250.0}, "test").html);
    EXPECT_EQ(channel<double>(run["replay"], "x").size(), std::min<std::size_t>(rows, 2));
    EXPECT_EQ(channel<float>(run["plots"], "t").size(), rows);
  }
}

TEST(RunView, DescribesTheVehicleAndTheSurface) {
  Scenario s = paper_force();
  s.plant.vehicle.tool_offset_B_m = Vec3(0.05, 0.0, 0.1);
  json run = run_of(view::run_to_view(s, synthetic(10), {}, "test").html);
  const double l = s.plant.vehicle.arm_length_m;
  EXPECT_EQ(run["vehicle"]["rotor_positions_B_m"], json::parse(
      "[[" + json(l).dump() + ",0.0,0.0],[" + json(-l).dump() + ",0.0,0.0],[0.0," +
      json(-l).dump() + ",0.0],[0.0," + json(l).dump() + ",0.0]]"));
  EXPECT_EQ(run["vehicle"]["tool_offset_B_m"], json::parse("[0.05,0.0,0.1]"));
  // The ceiling at 5 m, normal down; its drawing 1 cm above it (half the 2 cm thickness).
  ASSERT_EQ(run["surfaces"].size(), 1u);
  EXPECT_EQ(run["surfaces"][0]["name"], "surface");
  EXPECT_EQ(run["surfaces"][0]["at_tool"], true);
  EXPECT_EQ(run["surfaces"][0]["normal_W"], json::parse("[0.0,0.0,-1.0]"));
  EXPECT_NEAR(run["surfaces"][0]["drawing"]["centre_W_m"][2].get<double>(), 5.01, 1e-12);
  // Its force on the vehicle: f_contact along the normal (no friction columns in this layout),
  // at every row (a replay rate above the samples').
  run = run_of(view::run_to_view(s, synthetic(10), {5000.0}, "test").html);
  const std::vector<double> fz = channel<double>(run["replay"], "f0_z");
  const std::vector<double> fx = channel<double>(run["replay"], "f0_x");
  ASSERT_EQ(fz.size(), 10u);
  for (std::size_t r = 0; r < fz.size(); ++r) {
    EXPECT_EQ(fz[r], -synthetic(10).at(r, io::TrajectoryTable::column("f_contact")));
    EXPECT_EQ(fx[r], 0.0);
  }
  s.plant.surface.stiffness_N_per_m = 0.0;  // no surface
  run = run_of(view::run_to_view(s, synthetic(10), {}, "test").html);
  EXPECT_TRUE(run["surfaces"].empty());
  EXPECT_FALSE(run["replay"]["channels"].contains("f0_x"));
}

TEST(RunView, DrawsEverySurfaceWithItsForceFrictionIncluded) {
  // A wall with friction and a ground touched at the centre of gravity: their columns in the
  // trajectory (its layout), each surface's force the sum of its normal and tangential parts.
  const Scenario s = io::load_scenario(io::resolve_scenario_source("wall-press"));
  const io::TrajectoryLayout layout = io::trajectory_layout(s);
  ASSERT_TRUE(layout.surface_friction);
  ASSERT_EQ(layout.planes, 1u);
  io::TrajectoryTable tr;
  tr.set_layout(layout);
  tr.rows = 3;
  tr.values.assign(3 * tr.columns(), 0.0);
  const auto set = [&](std::size_t r, const char* c, double v) {
    tr.values[r * tr.columns() + tr.find(c).value()] = v;
  };
  for (std::size_t r = 0; r < 3; ++r) {
    const double k = static_cast<double>(r);
    set(r, "t", 0.001 * k);
    set(r, "x", 0.5);
    set(r, "z", 1.5);
    set(r, "f_contact", 5.0 + k);
    set(r, "f_t_y", 0.25 * k);
    set(r, "f_t_z", -1.5);
    set(r, "plane0_f_contact", 2.0 * k);
    set(r, "plane0_f_t_x", 0.125);
  }
  const json run = run_of(view::run_to_view(s, tr, {5000.0}, "test").html);
  ASSERT_EQ(run["surfaces"].size(), 2u);
  EXPECT_EQ(run["surfaces"][0]["name"], "surface");
  EXPECT_EQ(run["surfaces"][0]["normal_W"], json::parse("[-1.0,0.0,0.0]"));
  EXPECT_EQ(run["surfaces"][1]["name"], "planes[0]");
  EXPECT_EQ(run["surfaces"][1]["at_tool"], false);  // touches: centre
  EXPECT_EQ(run["surfaces"][1]["normal_W"], json::parse("[0.0,0.0,1.0]"));
  for (std::size_t r = 0; r < 3; ++r) {
    const double k = static_cast<double>(r);
    EXPECT_EQ(channel<double>(run["replay"], "f0_x")[r], -(5.0 + k));  // the wall pushes -x
    EXPECT_EQ(channel<double>(run["replay"], "f0_y")[r], 0.25 * k);
    EXPECT_EQ(channel<double>(run["replay"], "f0_z")[r], -1.5);
    EXPECT_EQ(channel<double>(run["replay"], "f1_x")[r], 0.125);
    EXPECT_EQ(channel<double>(run["replay"], "f1_z")[r], 2.0 * k);  // the ground pushes +z
  }
}

TEST(RunView, ScenarioTextCannotCloseThePagesElements) {
  Scenario s = paper_force();
  s.name = "a</script><script>alert(1)</script> & \"b\"";
  const std::string html = view::run_to_view(s, synthetic(3), {}, "test").html;
  // Two <script> elements, each closed once: the run's and the bundle's.
  std::size_t closings = 0;
  for (std::size_t at = html.find("</script"); at != std::string::npos;
       at = html.find("</script", at + 1)) {
    ++closings;
  }
  EXPECT_EQ(closings, 2u);
  EXPECT_NE(html.find("<title>quadforce view: a&lt;/script&gt;&lt;script&gt;alert(1)&lt;/script&gt; "
                      "&amp; &quot;b&quot;</title>"),
            std::string::npos);
  EXPECT_EQ(run_of(html)["scenario"], s.name);  // the JSON's \u escapes read back the same text
}

TEST(RunView, SameRunSamePage) {
  const Scenario s = paper_force();
  EXPECT_EQ(view::run_to_view(s, synthetic(500), {}, "test").html,
            view::run_to_view(s, synthetic(500), {}, "test").html);
}

TEST(RunView, RefusesBadInput) {
  const Scenario s = paper_force();
  EXPECT_THROW(view::run_to_view(s, synthetic(0), {}, "test"), std::invalid_argument);
  EXPECT_THROW(view::run_to_view(s, synthetic(10), {0.0}, "test"), std::invalid_argument);
  EXPECT_THROW(view::run_to_view(s, synthetic(10), {-1.0}, "test"), std::invalid_argument);
  EXPECT_THROW(view::run_to_view(s, synthetic(10), {std::nan("")}, "test"), std::invalid_argument);
  io::TrajectoryTable backwards = synthetic(3);
  backwards.values[2 * io::kTrajectoryColumnCount] = 0.0005;  // t of row 3 before row 2's
  EXPECT_THROW(view::run_to_view(s, backwards, {}, "test"), std::invalid_argument);
}

}  // namespace
