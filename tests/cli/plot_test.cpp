// `quadforce plot`, run as a user would: the eight figure files, overlays with labels,
// byte-identical output, and each error (with no figure file left behind). Every test runs in
// a fresh temporary directory on short runs (21 s, one sample per 10 ms: contact at ~10 s, the
// yaw turn starting at 20 s, so that every figure has something to show); the suite draws
// figures only a few times, as each call takes a second or two.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/command_fixture.hpp"
#include "support/forged_outputs.hpp"
#include "support/text_assertions.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using quadforce::testing_support::contains;
using quadforce::testing_support::starts_with;

const std::vector<std::string> kFigures{
    "fig5_altitude.png",       "fig5_altitude.svg",       "fig6a_force.png", "fig6a_force.svg",
    "fig6b_altitude_zoom.png", "fig6b_altitude_zoom.svg", "fig6c_yaw.png",   "fig6c_yaw.svg"};
const std::set<std::string> kRunFiles{"scenario.yaml", "summary.json", "trajectory.csv"};
const std::string kAdvice =
    "quadforce plot needs Python 3 with matplotlib: install Debian's python3-matplotlib "
    "(scripts/install-deps.sh does it), or set QUADFORCE_PYTHON";
const std::string kPngSignature("\x89PNG\r\n\x1a\n", 8);

using quadforce::testing_support::names_in;
using quadforce::testing_support::read_file;
using quadforce::testing_support::write_file;
using quadforce::testing_support::relist;
using Result = quadforce::testing_support::CommandResult;

class Plot : public quadforce::testing_support::TempDirTest {
 protected:
  Result quadforce(const std::vector<std::string>& args,
                   const std::vector<std::string>& env = {}) const {
    return command(QUADFORCE_CLI, args, env);
  }

  /// A short run of `scenario` in directory `name`: for paper-force contact at ~10 s and the yaw
  /// turn from 20 s, 2101 rows; its trajectory in `format` (--trajectory).
  void make_run(const std::string& name, const std::vector<std::string>& sets = {},
                const std::string& format = "csv",
                const std::string& scenario = "paper-force") const {
    std::vector<std::string> args{"run", scenario, "--set", "duration=21",
                                  "--set", "output.dt=0.01", "--trajectory", format};
    for (const std::string& s : sets) {
      args.push_back("--set");
      args.push_back(s);
    }
    args.push_back("--out");
    args.push_back(name);
    const Result r = quadforce(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  /// The test directory holds exactly these entries (no figures, no staging directory).
  void expect_entries(const std::set<std::string>& names) const {
    std::set<std::string> expected = names;
    EXPECT_EQ(names_in(dir_), expected);
  }

  /// A failed plot: non-zero exit, the causes on stderr, and no figure file anywhere.
  void expect_failure(const Result& r, const std::vector<std::string>& causes,
                      const std::set<std::string>& entries) const {
    EXPECT_NE(r.exit_code, 0);
    EXPECT_TRUE(starts_with(r.err, "quadforce: error: ")) << r.err;
    for (const std::string& c : causes) EXPECT_TRUE(contains(r.err, c));
    EXPECT_TRUE(r.out.empty()) << r.out;
    expect_entries(entries);
    for (const std::string& e : entries) {
      if (!fs::is_directory(path(e))) continue;
      for (const std::string& name : names_in(path(e))) {
        EXPECT_EQ(name.rfind("fig", 0), std::string::npos) << e << "/" << name;
      }
    }
  }
};

void expect_figures(const fs::path& dir) {
  for (const std::string& name : kFigures) {
    SCOPED_TRACE(name);
    const std::string bytes = read_file(dir / name);
    if (name.ends_with(".png")) {
      EXPECT_TRUE(starts_with(bytes, kPngSignature));
      EXPECT_GT(bytes.size(), 10000u);
    } else {
      EXPECT_TRUE(contains(bytes, "<svg"));
      EXPECT_TRUE(contains(bytes, "</svg>"));
    }
  }
}

TEST_F(Plot, HelpNamesTheArgumentsAndFiles) {
  const Result r = quadforce({"plot", "--help"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "quadforce plot [OPTIONS] RUN_DIR..."));
  for (const char* part : {"--out", "--label", "fig5_altitude", "fig6c_yaw", "QUADFORCE_PYTHON"}) {
    EXPECT_TRUE(contains(r.out, part));
  }
  EXPECT_TRUE(contains(quadforce({"--help"}).out, "plot"));
}

TEST_F(Plot, OneRunWritesTheEightFilesIntoItsDirectory) {
  make_run("run");
  const Result r = quadforce({"plot", "run"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string listed;
  for (const std::string& name : kFigures) listed += "wrote run/" + name + "\n";
  EXPECT_EQ(r.out, listed);
  EXPECT_TRUE(r.err.empty()) << r.err;

  std::set<std::string> expected = kRunFiles;
  expected.insert(kFigures.begin(), kFigures.end());
  EXPECT_EQ(names_in(path("run")), expected);
  expect_figures(path("run"));
  expect_entries({"run"});  // no staging directory left beside it
  // The figures join the run's files in its manifest (docs/outputs.md).
  std::set<std::string> in_manifest;
  const nlohmann::json manifest =
      nlohmann::json::parse(read_file(path("run/.quadforce-manifest.json")));
  for (const auto& f : manifest.at("files")) in_manifest.insert(f.at("name").get<std::string>());
  EXPECT_EQ(in_manifest, expected);
  // Titled by the scenario's name, and first contact is marked with its time.
  const std::string svg = read_file(path("run/fig6a_force.svg"));
  EXPECT_TRUE(contains(svg, "Contact force: paper-force"));
  EXPECT_TRUE(contains(svg, "first contact at 10."));

  // The same input again (here into other directories) gives the same bytes, whether the
  // figures are drawn in one process or side by side in two (QUADFORCE_PLOT_JOBS; by default
  // one per idle CPU). (One test for both, to plot only twice more.)
  for (const char* jobs : {"1", "2"}) {
    SCOPED_TRACE(jobs);
    const std::string out = std::string("again-") + jobs;
    const Result again = quadforce({"plot", "run", "--out", out},
                                   {std::string("QUADFORCE_PLOT_JOBS=") + jobs});
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_TRUE(again.err.empty()) << again.err;
    for (const std::string& name : kFigures) {
      SCOPED_TRACE(name);
      EXPECT_TRUE(read_file(path("run/" + name)) == read_file(path(out + "/" + name)));
    }
  }
  // Nothing that varies between invocations or machines: no date, no software version.
  EXPECT_FALSE(contains(read_file(path("run/fig5_altitude.svg")), "<dc:date>"));
  EXPECT_FALSE(contains(read_file(path("run/fig5_altitude.png")), "Software"));
}

TEST_F(Plot, SeveralRunsAreOverlaidAndNamedByTheirLabels) {
  make_run("soft");
  make_run("stiff", {"environment.surface.stiffness=5000"});
  const Result r = quadforce({"plot", "soft", "stiff", "--out", "figures/both", "--label",
                              "soft ceiling", "--label", "stiff ceiling"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "wrote figures/both/fig6b_altitude_zoom.svg\n"));
  EXPECT_EQ(names_in(path("figures/both")), std::set<std::string>(kFigures.begin(), kFigures.end()));
  expect_figures(path("figures/both"));
  for (const std::string& name : kFigures) {
    if (!name.ends_with(".svg")) continue;
    SCOPED_TRACE(name);
    const std::string svg = read_file(path("figures/both/" + name));
    EXPECT_TRUE(contains(svg, ">soft ceiling</text>"));
    EXPECT_TRUE(contains(svg, ">stiff ceiling</text>"));
  }
  EXPECT_EQ(names_in(path("soft")), kRunFiles);  // the runs themselves are left alone
  EXPECT_EQ(names_in(path("stiff")), kRunFiles);
  expect_entries({"soft", "stiff", "figures"});
}

TEST_F(Plot, ARunWithTrajectoryNpyGivesTheSameFigures) {
  // The same doubles as the CSV's, so the same bytes in every figure.
  make_run("csv");
  make_run("npy", {}, "npy");
  const std::set<std::string> npy_files{"scenario.yaml", "summary.json", "trajectory.npy"};
  ASSERT_EQ(names_in(path("npy")), npy_files);
  const Result from_csv = quadforce({"plot", "csv", "--out", "figures-csv"});
  ASSERT_EQ(from_csv.exit_code, 0) << from_csv.err;
  const Result from_npy = quadforce({"plot", "npy", "--out", "figures-npy"});
  ASSERT_EQ(from_npy.exit_code, 0) << from_npy.err;
  EXPECT_TRUE(from_npy.err.empty()) << from_npy.err;
  expect_figures(path("figures-npy"));
  for (const std::string& name : kFigures) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(read_file(path("figures-csv/" + name)) == read_file(path("figures-npy/" + name)));
  }
  EXPECT_EQ(names_in(path("npy")), npy_files);
}

TEST_F(Plot, ARunDirectoryWithBothTrajectories) {
  make_run("run");
  make_run("npy", {}, "npy");
  fs::copy_file(path("npy/trajectory.npy"), path("run/trajectory.npy"));
  expect_failure(quadforce({"plot", "run"}),
                 {"run: holds both trajectory.csv and trajectory.npy"}, {"run", "npy"});
}

TEST_F(Plot, ABadTrajectoryNpy) {
  const std::set<std::string> files{"scenario.yaml", "summary.json", "trajectory.npy"};
  make_run("run", {}, "npy");
  const std::string npy = read_file(path("run/trajectory.npy"));
  // A column renamed in the header (same length, so the header stays well formed).
  std::string renamed = npy;
  const std::size_t at = renamed.find("('z_cmd', '<f8')");
  ASSERT_NE(at, std::string::npos);
  renamed.replace(at, 16, "('z_cmX', '<f8')");
  write_file(path("run/trajectory.npy"), renamed);
  relist(path("run"));
  expect_failure(quadforce({"plot", "run"}), {"run/trajectory.npy: missing column 'z_cmd'"},
                 {"run"});
  // No rows.
  std::string empty = npy.substr(0, npy.find('\n') + 1);
  const std::size_t shape = empty.find("'shape': (2101,), }");
  ASSERT_NE(shape, std::string::npos);
  empty.replace(shape, 19, "'shape': (0,), }   ");
  write_file(path("run/trajectory.npy"), empty);
  relist(path("run"));
  expect_failure(quadforce({"plot", "run"}), {"run/trajectory.npy: no data rows"}, {"run"});
  // Not a .npy file at all.
  write_file(path("run/trajectory.npy"), "t,x,y\n0,0,0\n");
  relist(path("run"));
  expect_failure(quadforce({"plot", "run"}), {"run/trajectory.npy: not a .npy file"}, {"run"});
  // Rows cut off: numpy says so.
  write_file(path("run/trajectory.npy"), npy.substr(0, npy.size() - 100));
  relist(path("run"));
  expect_failure(quadforce({"plot", "run"}), {"run/trajectory.npy: cannot read the numbers"},
                 {"run"});
  EXPECT_EQ(names_in(path("run")), files);
}

TEST_F(Plot, ARunDirectoryThatDoesNotExist) {
  expect_failure(quadforce({"plot", "nowhere"}), {"nowhere: no such run directory"}, {});
  make_run("run");
  expect_failure(quadforce({"plot", "run", "nowhere", "--out", "figures"}),
                 {"nowhere: no such run directory"}, {"run"});
}

TEST_F(Plot, ARunDirectoryWithoutTrajectory) {
  fs::create_directory(path("empty"));
  expect_failure(quadforce({"plot", "empty"}),
                 {"empty: no .quadforce-manifest.json: not a complete output"}, {"empty"});
  EXPECT_TRUE(fs::is_empty(path("empty")));
}

TEST_F(Plot, ATrajectoryMissingAColumn) {
  make_run("run");
  std::string csv = read_file(path("run/trajectory.csv"));
  const std::size_t at = csv.find(",z_cmd,");
  ASSERT_NE(at, std::string::npos);
  csv.replace(at, 7, ",z_command,");
  write_file(path("run/trajectory.csv"), csv);
  relist(path("run"));
  expect_failure(quadforce({"plot", "run"}), {"run/trajectory.csv: missing column 'z_cmd'"},
                 {"run"});
  EXPECT_EQ(names_in(path("run")), kRunFiles);
}

TEST_F(Plot, ATrajectoryWithoutRows) {
  make_run("run");
  const std::string csv = read_file(path("run/trajectory.csv"));
  write_file(path("run/trajectory.csv"), csv.substr(0, csv.find('\n') + 1));
  relist(path("run"));
  expect_failure(quadforce({"plot", "run"}), {"run/trajectory.csv: no data rows"}, {"run"});
  EXPECT_EQ(names_in(path("run")), kRunFiles);
}

TEST_F(Plot, ATrajectoryWithABadNumber) {
  // Drawn by two processes (QUADFORCE_PLOT_JOBS=2), each reading the file, or by one: the
  // same message, the file and line named, once, and no figure.
  make_run("run");
  std::string csv = read_file(path("run/trajectory.csv"));
  std::size_t at = 0;
  for (int line = 1; line < 300; ++line) at = csv.find('\n', at) + 1;
  std::size_t z = at;  // the fourth column: t,x,y,z
  for (int comma = 0; comma < 3; ++comma) z = csv.find(',', z) + 1;
  ASSERT_EQ(csv.substr(0, 8), "t,x,y,z,");
  csv.replace(z, csv.find(',', z) - z, "abc");
  write_file(path("run/trajectory.csv"), csv);
  relist(path("run"));
  for (const char* jobs : {"1", "2"}) {
    SCOPED_TRACE(jobs);
    const Result r = quadforce({"plot", "run"}, {std::string("QUADFORCE_PLOT_JOBS=") + jobs});
    expect_failure(r, {"run/trajectory.csv:300: column z: expected a number, got 'abc'"},
                   {"run"});
    EXPECT_EQ(r.err.find("quadforce: error:"), r.err.rfind("quadforce: error:")) << r.err;
    EXPECT_EQ(names_in(path("run")), kRunFiles);
  }
  expect_failure(quadforce({"plot", "run"}, {"QUADFORCE_PLOT_JOBS=two"}),
                 {"QUADFORCE_PLOT_JOBS: expected a positive integer, got 'two'"}, {"run"});
}

TEST_F(Plot, ARunChangedAfterItWasWrittenIsRefused) {
  // The manifest's sizes vouch for the files (docs/outputs.md): an edit that changes a size
  // is caught before Python starts, and nothing is drawn.
  make_run("run");
  const std::string csv = read_file(path("run/trajectory.csv"));
  write_file(path("run/trajectory.csv"), csv + csv.substr(csv.rfind('\n', csv.size() - 2) + 1));
  expect_failure(quadforce({"plot", "run"}),
                 {"run/trajectory.csv: ", "but the manifest lists", "changed after it was written"},
                 {"run"});
  EXPECT_EQ(names_in(path("run")), kRunFiles);
  // Without its manifest (a write interrupted, or a directory made by hand) it is not read.
  fs::remove(path("run/.quadforce-manifest.json"));
  expect_failure(quadforce({"plot", "run"}), {"run: no .quadforce-manifest.json"}, {"run"});
}

TEST_F(Plot, NumbersNoRunWritesAreRefusedInEverySpelling) {
  // Non-finite values (each spelling numpy and from_chars read), a magnitude beyond 1e15, and
  // a time after the run's end, in a CSV whose manifest was made to match: the script's own
  // check names the file, the row and the column, and nothing is drawn.
  make_run("run");
  const std::string good = read_file(path("run/trajectory.csv"));
  const auto with_field = [&](int column, const std::string& text) {
    std::string csv = good;
    std::size_t at = 0;
    for (int line = 1; line < 10; ++line) at = csv.find('\n', at) + 1;  // row 9 (line 10)
    for (int comma = 0; comma < column; ++comma) at = csv.find(',', at) + 1;
    csv.replace(at, csv.find_first_of(",\n", at) - at, text);
    return csv;
  };
  for (const char* text : {"nan", "NaN", "-inf", "Infinity", "-Infinity", "1e300"}) {
    SCOPED_TRACE(text);
    write_file(path("run/trajectory.csv"), with_field(3, text));  // z
    relist(path("run"));
    expect_failure(quadforce({"plot", "run"}), {"run/trajectory.csv: row 9, column z is"},
                   {"run"});
  }
  write_file(path("run/trajectory.csv"), with_field(0, "1e9"));  // t, after the 21 s run
  relist(path("run"));
  expect_failure(quadforce({"plot", "run"}), {"run/trajectory.csv: row 10: expected t >= 0 s and increasing, found 0.09"},
                 {"run"});
  std::string last = good;
  const std::size_t row = last.rfind('\n', last.size() - 2) + 1;
  last.replace(row, last.find(',', row) - row, "21.5");
  write_file(path("run/trajectory.csv"), last);
  relist(path("run"));
  expect_failure(quadforce({"plot", "run"}),
                 {"run/trajectory.csv: row 2101: t = 21.5 s is after the end of the run"}, {"run"});
  EXPECT_EQ(names_in(path("run")), kRunFiles);
}

TEST_F(Plot, NonFiniteNumbersInATrajectoryNpyAreRefused) {
  make_run("run", {}, "npy");
  std::string npy = read_file(path("run/trajectory.npy"));
  const std::size_t data = npy.size() - 2101 * 32 * 8;
  for (const double v : {std::nan(""), -HUGE_VAL}) {
    std::string bad = npy;
    std::memcpy(bad.data() + data + (7 * 32 + 3) * 8, &v, 8);  // row 8, column z
    write_file(path("run/trajectory.npy"), bad);
    relist(path("run"));
    expect_failure(quadforce({"plot", "run"}), {"run/trajectory.npy: row 8, column z is"},
                   {"run"});
  }
}

TEST_F(Plot, SeveralRunsNeedAnOutputDirectory) {
  make_run("a");
  make_run("b");
  expect_failure(quadforce({"plot", "a", "b"}), {"2 runs to overlay need --out DIR"}, {"a", "b"});
  EXPECT_EQ(names_in(path("a")), kRunFiles);
  EXPECT_EQ(names_in(path("b")), kRunFiles);
  // tools/plot_runs.py by itself: the same arguments, the same message.
  const Result standalone =
      command("/usr/bin/python3", {std::string(QUADFORCE_SOURCE_DIR) + "/tools/plot_runs.py", "a", "b"});
  expect_failure(standalone, {"2 runs to overlay need --out DIR"}, {"a", "b"});
}

TEST_F(Plot, PythonThatCannotBeStarted) {
  make_run("run");
  const Result r = quadforce({"plot", "run"}, {"QUADFORCE_PYTHON=/nonexistent/python3"});
  expect_failure(r, {"cannot start /nonexistent/python3", kAdvice}, {"run"});
  EXPECT_EQ(names_in(path("run")), kRunFiles);
}

TEST_F(Plot, PythonWithoutMatplotlib) {
  make_run("run");
  // -S: no site-packages, so neither numpy nor matplotlib can be imported.
  const fs::path wrapper = path("python-without-site");
  write_file(wrapper, "#!/bin/sh\nexec /usr/bin/python3 -S \"$@\"\n");
  fs::permissions(wrapper, fs::perms::owner_all);
  const Result r = quadforce({"plot", "run", "--out", "figures"},
                             {"QUADFORCE_PYTHON=" + wrapper.string()});
  expect_failure(r, {wrapper.string() + " (running /usr/bin/python3) cannot import numpy and matplotlib",
                     kAdvice},
                 {"run", "python-without-site"});
  EXPECT_EQ(names_in(path("run")), kRunFiles);
}


/// How many times `needle` occurs in `text`.
std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size())) {
    ++n;
  }
  return n;
}

TEST_F(Plot, TheZoomPanelsAreExtraAxes) {
  // Fig. 5: the step of z_ref; Fig. 6a: the first second of contact; Fig. 6c: the yaw error.
  // Each is a second axes in the SVG (matplotlib names them axes_1, axes_2).
  make_run("run");
  const Result r = quadforce({"plot", "run", "--format", "svg"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"fig5_altitude.svg", "fig6a_force.svg", "fig6c_yaw.svg"}) {
    SCOPED_TRACE(name);
    const std::string svg = read_file(path("run") / name);
    EXPECT_EQ(count(svg, "<g id=\"axes_"), 2u);
  }
  EXPECT_TRUE(contains(read_file(path("run/fig6a_force.svg")), "first 1 s of contact"));
  EXPECT_TRUE(contains(read_file(path("run/fig6c_yaw.svg")), "(mrad)"));
  // --format svg: no PNG.
  EXPECT_FALSE(fs::exists(path("run/fig5_altitude.png")));
}

TEST_F(Plot, OptionsChooseTheFiguresFormatsSizeAndTitle) {
  make_run("run");
  const Result r = quadforce({"plot", "run", "--out", "paper", "--figures",
                              "fig6a_force,fig5_altitude", "--format", "pdf,svg", "--no-title",
                              "--width-in", "3.5", "--height-in", "2.6", "--font-size", "8"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(names_in(path("paper")),
            (std::set<std::string>{"fig5_altitude.pdf", "fig5_altitude.svg", "fig6a_force.pdf",
                                   "fig6a_force.svg"}));
  EXPECT_TRUE(starts_with(read_file(path("paper/fig6a_force.pdf")), "%PDF-"));
  const std::string svg = read_file(path("paper/fig6a_force.svg"));
  // No title: neither the figure's name nor the scenario's appears as text.
  EXPECT_FALSE(contains(svg, "Contact force")) << "a title is drawn";
  EXPECT_FALSE(contains(svg, "paper-force"));
  EXPECT_FALSE(contains(svg, "zoom:")) << "the zoom panel's caption is drawn";
  EXPECT_FALSE(contains(read_file(path("paper/fig5_altitude.svg")), "Altitude tracking"));
  EXPECT_FALSE(contains(read_file(path("paper/fig5_altitude.svg")), "zoom:"));
  // 3.5 in x 2.6 in at the SVG's 72 pt per inch, exactly (the layout fits into the size).
  EXPECT_TRUE(contains(svg, "width=\"252pt\" height=\"187.2pt\"")) << svg.substr(0, 400);
  // 8 pt labels; the default's 10 pt is gone.
  EXPECT_TRUE(contains(svg, "font: 8px 'DejaVu Sans'"));
  EXPECT_FALSE(contains(svg, "font: 10px"));
}

TEST_F(Plot, FiguresWithNothingToShowAreSkippedUnlessNamed) {
  // paper-altitude: no force reference (f_desired = 0) and no yaw motion.
  make_run("run", {}, "csv", "paper-altitude");
  const Result r = quadforce({"plot", "run", "--format", "svg"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "skipped fig6a_force: no run has both a force reference"));
  EXPECT_TRUE(contains(r.out, "skipped fig6c_yaw: no yaw motion"));
  EXPECT_TRUE(contains(r.out, "wrote run/fig5_altitude.svg\n"));
  EXPECT_TRUE(contains(r.out, "wrote run/fig6b_altitude_zoom.svg\n"));
  EXPECT_FALSE(fs::exists(path("run/fig6a_force.svg")));
  EXPECT_FALSE(fs::exists(path("run/fig6c_yaw.svg")));
  // Named, it is drawn.
  const Result named = quadforce({"plot", "run", "--figures", "fig6c_yaw", "--format", "svg",
                                  "--out", "yaw"});
  ASSERT_EQ(named.exit_code, 0) << named.err;
  EXPECT_EQ(named.out, "wrote yaw/fig6c_yaw.svg\n");
}

TEST_F(Plot, ADivergingRunIsDrawnOnARobustScaleAndSaysSo) {
  // The last 0.5 % of the samples fly 30 m below the ceiling: the axis keeps the millimetres
  // of the rest, and the legend says how far the data goes.
  make_run("run");
  std::istringstream in(read_file(path("run/trajectory.csv")));
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  std::vector<std::string> header;
  {
    std::istringstream h(lines[0]);
    for (std::string name; std::getline(h, name, ',');) header.push_back(name);
  }
  const auto z_column = static_cast<std::size_t>(
      std::find(header.begin(), header.end(), "z") - header.begin());
  ASSERT_LT(z_column, header.size());
  const std::size_t rows = lines.size() - 1;
  std::string csv = lines[0] + "\n";
  for (std::size_t i = 1; i <= rows; ++i) {
    std::vector<std::string> fields;
    std::istringstream row(lines[i]);
    for (std::string f; std::getline(row, f, ',');) fields.push_back(f);
    if (i > rows - rows / 200) fields[z_column] = "-25";  // z - z_e = -30000 mm
    for (std::size_t c = 0; c < fields.size(); ++c) csv += (c ? "," : "") + fields[c];
    csv += "\n";
  }
  write_file(path("run/trajectory.csv"), csv);
  relist(path("run"));
  const Result r = quadforce({"plot", "run", "--figures", "fig6b_altitude_zoom", "--format",
                              "svg"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string svg = read_file(path("run/fig6b_altitude_zoom.svg"));
  EXPECT_TRUE(contains(svg, "off scale: z - z_e (mm) spans -3e+04 to")) << svg.size();
  EXPECT_FALSE(contains(svg, ">−30000<")) << "the axis runs to -30000 mm";
}

TEST_F(Plot, BadFigureOptions) {
  make_run("run");
  expect_failure(quadforce({"plot", "run", "--figures", "fig5_altitude,fig7"}),
                 {"--figures: unknown name 'fig7'", "fig6c_yaw"}, {"run"});
  expect_failure(quadforce({"plot", "run", "--format", "png,jpg"}),
                 {"--format: unknown name 'jpg'", "png, svg, pdf"}, {"run"});
  expect_failure(quadforce({"plot", "run", "--figures", ""}), {"--figures: expected"}, {"run"});
  const Result size = quadforce({"plot", "run", "--width-in", "0"});
  EXPECT_NE(size.exit_code, 0) << size.err;  // CLI11 refuses it, before Python starts
  EXPECT_TRUE(contains(size.err, "--width-in: expected a positive number of inches, got '0'"))
      << size.err;
  EXPECT_EQ(names_in(path("run")), kRunFiles);
}

}  // namespace
