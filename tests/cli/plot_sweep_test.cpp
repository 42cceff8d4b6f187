// `quadforce plot SWEEP_DIR`: the maps of a sweep (tools/plot_sweep.py), run as a user would:
// a heatmap of a 2 x 2 sweep with a rejected run, a line plot, and each error (with no figure
// left behind). The sweep is short (11 s, contact at 10 s) and drawn three times.
#include <gtest/gtest.h>

#include "support/command_fixture.hpp"
#include "support/forged_outputs.hpp"
#include "support/text_assertions.hpp"

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using quadforce::testing_support::contains;
using quadforce::testing_support::names_in;
using quadforce::testing_support::read_file;
using quadforce::testing_support::starts_with;
using Result = quadforce::testing_support::CommandResult;

const std::string kPngSignature("\x89PNG\r\n\x1a\n", 8);
const std::string kStiffness = "environment.surface.stiffness";
const std::set<std::string> kSweepFiles{"results.csv", "sweep.yaml"};

class PlotSweep : public quadforce::testing_support::TempDirTest {
 protected:
  Result quadforce(const std::vector<std::string>& args) const {
    return command(QUADFORCE_CLI, args);
  }

  /// 2 x 2: k_e 500 and 5000 N/m on a log range, mass -1 (rejected by the loader) and 1 kg.
  void make_sweep() const {
    const Result r = quadforce({"sweep", "paper-force", "--param", kStiffness + "=500:5000:2:log",
                                "--param", "vehicle.mass=-1,1", "--set", "duration=11", "--set",
                                "output.dt=0.1", "--threads", "1", "--allow-rejected", "--out",
                                "sw"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  /// A failed plot: non-zero exit, the causes on stderr, the sweep directory untouched.
  void expect_failure(const Result& r, const std::vector<std::string>& causes) const {
    EXPECT_NE(r.exit_code, 0);
    EXPECT_TRUE(starts_with(r.err, "quadforce: error: ")) << r.err;
    for (const std::string& c : causes) EXPECT_TRUE(contains(r.err, c)) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(names_in(path("sw")), kSweepFiles);
  }
};

void expect_figure(const fs::path& file) {
  SCOPED_TRACE(file.string());
  const std::string bytes = read_file(file);
  if (file.extension() == ".png") {
    EXPECT_TRUE(starts_with(bytes, kPngSignature));
    EXPECT_GT(bytes.size(), 10000u);
  } else {
    EXPECT_TRUE(contains(bytes, "<svg"));
    EXPECT_TRUE(contains(bytes, "</svg>"));
  }
}

TEST_F(PlotSweep, AHeatmapPerMetricWithTheStatusesAndTheLogAxis) {
  make_sweep();
  const Result r = quadforce({"plot", "sw", "--x", kStiffness, "--y", "vehicle.mass", "--metric",
                              "impact_peak_force_N", "--metric", "contact_time_s"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::set<std::string> expected = kSweepFiles;
  for (const char* metric : {"impact_peak_force_N", "contact_time_s"}) {
    for (const char* ext : {".png", ".svg"}) {
      const std::string name =
          std::string("map_") + metric + "__" + kStiffness + "__vehicle.mass" + ext;
      expected.insert(name);
      EXPECT_TRUE(contains(r.out, "wrote sw/" + name + "\n")) << r.out;
      expect_figure(path("sw/" + name));
    }
  }
  EXPECT_EQ(names_in(path("sw")), expected);
  const std::string svg =
      read_file(path("sw/map_impact_peak_force_N__" + kStiffness + "__vehicle.mass.svg"));
  // The colour bar names the metric and its unit; the rejected runs (mass -1) are hatched with
  // a legend; their null metric has its own colour; the stiffness axis is ticked at its values.
  EXPECT_TRUE(contains(svg, "impact_peak_force_N (N)"));
  EXPECT_TRUE(contains(svg, "rejected (value refused)"));
  EXPECT_TRUE(contains(svg, "none (null metric)"));
  EXPECT_TRUE(contains(svg, ">5000</text>"));
  EXPECT_FALSE(contains(svg, "diverged"));  // no run diverged: no legend entry for it

  // Deterministic: the same sweep drawn again (into another directory) gives the same bytes.
  const Result again = quadforce({"plot", "sw", "--x", kStiffness, "--y", "vehicle.mass",
                                  "--metric", "impact_peak_force_N", "--out", "again"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  for (const char* ext : {".png", ".svg"}) {
    const std::string name = "map_impact_peak_force_N__" + kStiffness + "__vehicle.mass" + ext;
    EXPECT_TRUE(read_file(path("sw/" + name)) == read_file(path("again/" + name))) << name;
  }
}

TEST_F(PlotSweep, EveryStatusHasItsHatchInTheLegend) {
  // The statuses the metrics give (unstable, no_contact) beside rejected, written into the rows
  // of the two ok runs (rows 2 and 4: mass 1 kg) as a sweep with them would write them.
  make_sweep();
  std::string csv = read_file(path("sw/results.csv"));
  for (const char* status : {",unstable,", ",no_contact,"}) {
    const std::size_t at = csv.find(",ok,");
    ASSERT_NE(at, std::string::npos);
    csv.replace(at, 4, status);
  }
  quadforce::testing_support::write_file(path("sw/results.csv"), csv);
  quadforce::testing_support::reseal_sweep(path("sw"));
  const Result r = quadforce({"plot", "sw", "--x", kStiffness, "--y", "vehicle.mass", "--metric",
                              "max_penetration_m", "--out", "figs"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string svg =
      read_file(path("figs/map_max_penetration_m__" + kStiffness + "__vehicle.mass.svg"));
  for (const char* entry : {"unstable", "no contact", "rejected (value refused)"}) {
    EXPECT_TRUE(contains(svg, entry)) << entry;
  }
}

TEST_F(PlotSweep, AResultsCsvThatItsSweepYamlDoesNotVouchForIsRefused) {
  // As sweep-merge checks a shard: the CRC-32 and the row count of sweep.yaml's record. An
  // edit that keeps the size (so the manifest's sizes still match) changes the CRC.
  make_sweep();
  const std::string good = read_file(path("sw/results.csv"));
  std::string csv = good;
  const std::size_t at = csv.find(",ok,");
  ASSERT_NE(at, std::string::npos);
  csv.replace(at, 4, ",OK,");
  quadforce::testing_support::write_file(path("sw/results.csv"), csv);
  expect_failure(quadforce({"plot", "sw", "--x", kStiffness, "--metric", "peak_force_N", "--out",
                            "figs"}),
                 {"sw/results.csv: does not match the CRC-32 recorded in sw/sweep.yaml"});
  EXPECT_FALSE(fs::exists(path("figs")));
  // A row dropped, with the CRC made to match: the row count still tells.
  csv = good.substr(0, good.rfind('\n', good.size() - 2) + 1);
  quadforce::testing_support::write_file(path("sw/results.csv"), csv);
  quadforce::testing_support::reseal_sweep(path("sw"));
  expect_failure(quadforce({"plot", "sw", "--x", kStiffness, "--metric", "peak_force_N", "--out",
                            "figs"}),
                 {"sw/results.csv: 3 rows, but sw/sweep.yaml records 4"});
}

TEST_F(PlotSweep, WithOnlyXALinePerValueOfTheOtherParam) {
  make_sweep();
  const Result r =
      quadforce({"plot", "sw", "--x", kStiffness, "--metric", "peak_force_N", "--out", "figs"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string name = "line_peak_force_N__" + kStiffness;
  EXPECT_EQ(names_in(path("figs")), (std::set<std::string>{name + ".png", name + ".svg"}));
  expect_figure(path("figs/" + name + ".png"));
  const std::string svg = read_file(path("figs/" + name + ".svg"));
  EXPECT_TRUE(contains(svg, "vehicle.mass = 1"));
  EXPECT_TRUE(contains(svg, "vehicle.mass = -1"));
  EXPECT_EQ(names_in(path("sw")), kSweepFiles);
}

TEST_F(PlotSweep, ALogUniformParamIsALogAxis) {
  // Draws spread over three decades of stiffness: on a linear axis the lower two would sit in
  // the first tenth of it. The log axis is ticked at powers of ten (matplotlib's mathtext).
  const Result sweep = quadforce({"sweep", "paper-force", "--param",
                                  kStiffness + "=loguniform:100:100000", "--samples", "12",
                                  "--set", "duration=0.2", "--threads", "1", "--out", "lu"});
  ASSERT_EQ(sweep.exit_code, 0) << sweep.err;
  const Result r =
      quadforce({"plot", "lu", "--x", kStiffness, "--metric", "final_z_m", "--out", "figs"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string svg = read_file(path("figs/line_final_z_m__" + kStiffness + ".svg"));
  EXPECT_TRUE(contains(svg, "$\\mathdefault{10^{3}}$")) << "no log axis";
  EXPECT_TRUE(contains(svg, "$\\mathdefault{10^{4}}$")) << "no log axis";
}

TEST_F(PlotSweep, ErrorsNameWhatIsThere) {
  make_sweep();
  expect_failure(quadforce({"plot", "sw", "--x", "vehicle.inertia", "--metric", "peak_force_N"}),
                 {"--x vehicle.inertia: not a swept param", kStiffness + ", vehicle.mass"});
  expect_failure(quadforce({"plot", "sw", "--x", kStiffness, "--y", "gravity", "--metric",
                            "peak_force_N"}),
                 {"--y gravity: not a swept param"});
  expect_failure(quadforce({"plot", "sw", "--x", kStiffness, "--metric", "peak_force"}),
                 {"--metric peak_force: not a column of sw/results.csv",
                  "its metrics are: contact_time_s, force_settling_after_contact_s"});
  expect_failure(quadforce({"plot", "sw", "--x", kStiffness}),
                 {"sw is a sweep directory", "--metric NAME"});
  expect_failure(quadforce({"plot", "sw", "--x", kStiffness, "--y", kStiffness, "--metric",
                            "peak_force_N"}),
                 {"--x and --y are both"});
  // The sweep options on a run directory.
  ASSERT_EQ(quadforce({"run", "paper-force", "--set", "duration=1", "--out", "run"}).exit_code, 0);
  const Result on_run = quadforce({"plot", "run", "--x", kStiffness, "--metric", "peak_force_N"});
  EXPECT_NE(on_run.exit_code, 0);
  EXPECT_TRUE(contains(on_run.err, "draw a sweep directory")) << on_run.err;
  EXPECT_TRUE(contains(on_run.err, "run is not one")) << on_run.err;
}

}  // namespace
