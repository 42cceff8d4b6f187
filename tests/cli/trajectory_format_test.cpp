// `quadforce run|replay --trajectory csv|npy|none`, run as a user would: which files each
// writes, trajectory.npy holding the CSV's numbers bit for bit, a bad value rejected, and a
// rerun in another format superseding the earlier trajectory. The C++ checks read the files
// themselves; when /usr/bin/python3 has numpy, one test also loads the file with numpy.
#include <gtest/gtest.h>

#include "support/command_fixture.hpp"
#include "support/text_assertions.hpp"
#include "support/trajectory_files.hpp"

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using quadforce::testing_support::bits_of;
using quadforce::testing_support::contains;
using quadforce::testing_support::parse_csv;
using quadforce::testing_support::parse_npy;
using quadforce::testing_support::names_in;
using quadforce::testing_support::read_file;
using quadforce::testing_support::write_file;
using Result = quadforce::testing_support::CommandResult;

class TrajectoryFormat : public quadforce::testing_support::TempDirTest {
 protected:
  Result quadforce(const std::vector<std::string>& args) const { return command(QUADFORCE_CLI, args); }

  /// 1.5 s of paper-force from just below the ceiling, every 10 ms: contact, force control.
  Result short_run(const std::string& out, const std::vector<std::string>& extra = {}) const {
    std::vector<std::string> args{"run",   "paper-force", "--set", "duration=1.5",
                                  "--set", "output.dt=0.01", "--set", "initial.position=[0, 0, 4.99]",
                                  "--set", "references.z=5.01", "--out", out};
    args.insert(args.end(), extra.begin(), extra.end());
    return quadforce(args);
  }

  /// trajectory.npy of `npy_dir` holds, bit for bit, the numbers of trajectory.csv in `csv_dir`.
  void expect_same_numbers(const std::string& csv_dir, const std::string& npy_dir) const {
    const auto csv = parse_csv(read_file(path(csv_dir + "/trajectory.csv")));
    ASSERT_EQ(csv.error, "");
    const auto npy = parse_npy(read_file(path(npy_dir + "/trajectory.npy")));
    ASSERT_EQ(npy.error, "");
    EXPECT_EQ(npy.major, 1);
    EXPECT_EQ(npy.minor, 0);
    EXPECT_EQ(npy.data_offset() % 64, 0u);
    EXPECT_EQ(npy.names, csv.names);
    EXPECT_EQ(npy.types, std::vector<std::string>(csv.names.size(), "<f8"));
    ASSERT_EQ(npy.rows, csv.rows.size());
    ASSERT_EQ(npy.data.size(), csv.rows.size() * csv.names.size() * 8);
    for (std::size_t i = 0; i < csv.rows.size(); ++i) {
      for (std::size_t j = 0; j < csv.names.size(); ++j) {
        ASSERT_EQ(bits_of(npy.value(i, j)), bits_of(csv.rows[i][j]))
            << "row " << i << " column " << csv.names[j];
      }
    }
  }
};

TEST_F(TrajectoryFormat, CsvIsTheDefault) {
  const Result plain = short_run("plain");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const Result csv = short_run("csv", {"--trajectory", "csv"});
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  EXPECT_TRUE(contains(csv.out, "wrote csv/trajectory.csv, summary.json, scenario.yaml"));
  EXPECT_EQ(names_in(path("csv")),
            (std::set<std::string>{"scenario.yaml", "summary.json", "trajectory.csv"}));
  EXPECT_TRUE(read_file(path("plain/trajectory.csv")) == read_file(path("csv/trajectory.csv")));
}

TEST_F(TrajectoryFormat, NpyHoldsTheNumbersOfTheCsv) {
  ASSERT_EQ(short_run("csv").exit_code, 0);
  const Result r = short_run("npy", {"--trajectory", "npy"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "wrote npy/trajectory.npy, summary.json, scenario.yaml"));
  EXPECT_TRUE(contains(r.out, "contact_time_s"));
  EXPECT_EQ(names_in(path("npy")),
            (std::set<std::string>{"scenario.yaml", "summary.json", "trajectory.npy"}));
  expect_same_numbers("csv", "npy");
  EXPECT_EQ(parse_npy(read_file(path("npy/trajectory.npy"))).rows, 151u);  // 0 ... 1.5 s
  EXPECT_EQ(read_file(path("csv/scenario.yaml")), read_file(path("npy/scenario.yaml")));
  // Deterministic, like the CSV.
  ASSERT_EQ(short_run("again", {"--trajectory", "npy"}).exit_code, 0);
  EXPECT_TRUE(read_file(path("npy/trajectory.npy")) == read_file(path("again/trajectory.npy")));
}

TEST_F(TrajectoryFormat, NoneWritesNoTrajectory) {
  const Result r = short_run("none", {"--trajectory", "none"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "contact_time_s"));
  EXPECT_TRUE(contains(r.out, "wrote none/summary.json, scenario.yaml"));
  EXPECT_EQ(names_in(path("none")), (std::set<std::string>{"scenario.yaml", "summary.json"}));
}

TEST_F(TrajectoryFormat, ABadValueIsRejected) {
  for (const char* bad : {"bogus", "CSV", "", "npz"}) {
    SCOPED_TRACE(bad);
    const Result r = short_run("out", {"--trajectory", bad});
    EXPECT_NE(r.exit_code, 0);
    EXPECT_TRUE(contains(r.err, "--trajectory"));
    EXPECT_TRUE(contains(r.err, "csv"));
    EXPECT_TRUE(contains(r.err, "npy"));
    EXPECT_TRUE(contains(r.err, "none"));
    EXPECT_FALSE(fs::exists(path("out")));
  }
  const Result help = quadforce({"run", "--help"});
  EXPECT_TRUE(contains(help.out, "--trajectory"));
}

TEST_F(TrajectoryFormat, ARerunSupersedesTheEarlierTrajectory) {
  ASSERT_EQ(short_run("run").exit_code, 0);
  write_file(path("run/notes.txt"), "mine\n");
  ASSERT_EQ(short_run("run", {"--trajectory", "npy"}).exit_code, 0);
  // The CSV of the earlier run would not match the new summary.json: it is gone. Other files
  // are left alone.
  EXPECT_EQ(names_in(path("run")),
            (std::set<std::string>{"notes.txt", "scenario.yaml", "summary.json", "trajectory.npy"}));
  ASSERT_EQ(short_run("run", {"--trajectory", "none"}).exit_code, 0);
  EXPECT_EQ(names_in(path("run")), (std::set<std::string>{"notes.txt", "scenario.yaml", "summary.json"}));
  ASSERT_EQ(short_run("run").exit_code, 0);
  EXPECT_EQ(names_in(path("run")),
            (std::set<std::string>{"notes.txt", "scenario.yaml", "summary.json", "trajectory.csv"}));
}

TEST_F(TrajectoryFormat, ADivergedRunWritesItsTrajectoryInTheChosenFormat) {
  ASSERT_EQ(short_run("run").exit_code, 0);
  // Diverges part way (cli_test: 10 ms control makes the roll loop's D term unstable): its
  // files up to the divergence replace the earlier run's, the CSV included (superseded).
  const Result r = short_run("run", {"--trajectory", "npy", "--set", "duration=3", "--set",
                                     "control_dt=0.01", "--set", "initial.attitude=[0.01, 0, 0]"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(contains(r.err, "simulation diverged at t = ")) << r.err;
  EXPECT_EQ(names_in(path("run")),
            (std::set<std::string>{"scenario.yaml", "summary.json", "trajectory.npy"}));
}

TEST_F(TrajectoryFormat, ReplayTakesTheOptionToo) {
  // Hover thrust on each rotor: m g / 4.
  write_file(path("rotors.csv"), "t,F_F,F_B,F_R,F_L\n0,2.4525,2.4525,2.4525,2.4525\n");
  const std::vector<std::string> args{"replay", "--inputs", "rotors.csv", "--set", "duration=0.5",
                                      "--set", "output.dt=0.01"};
  std::vector<std::string> csv_args = args;
  csv_args.insert(csv_args.end(), {"--out", "csv"});
  ASSERT_EQ(quadforce(csv_args).exit_code, 0);
  std::vector<std::string> npy_args = args;
  npy_args.insert(npy_args.end(), {"--out", "npy", "--trajectory", "npy"});
  const Result r = quadforce(npy_args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "wrote npy/trajectory.npy, summary.json, scenario.yaml"));
  expect_same_numbers("csv", "npy");
}

TEST_F(TrajectoryFormat, NumpyLoadsItAsTheCsvColumns) {
  if (command("/usr/bin/python3", {"-c", "import numpy"}).exit_code != 0) {
    GTEST_SKIP() << "/usr/bin/python3 with numpy is not available";
  }
  ASSERT_EQ(short_run("csv").exit_code, 0);
  ASSERT_EQ(short_run("npy", {"--trajectory", "npy"}).exit_code, 0);
  // The documented one-liner, numpy.load(...)["f_contact"]; every column equal to the CSV's
  // bit for bit; and, with a numpy that pads headers for growth (1.24 and later), the very
  // bytes numpy.save writes for the loaded array.
  const std::string script = R"(
import io, sys
import numpy as np
a = np.load(sys.argv[1], allow_pickle=False)
names = open(sys.argv[2]).readline().strip().split(",")
assert a.ndim == 1 and list(a.dtype.names) == names, a.dtype
assert all(a.dtype[n] == np.dtype("<f8") for n in names)
c = np.loadtxt(sys.argv[2], delimiter=",", skiprows=1, ndmin=2)
b = np.stack([a[n] for n in names], axis=1)
assert b.shape == c.shape, (b.shape, c.shape)
assert np.array_equal(b.view(np.uint64), c.view(np.uint64))
f = np.load(sys.argv[1])["f_contact"]
assert f.max() > 0
if hasattr(np.lib.format, "GROWTH_AXIS_MAX_DIGITS"):
    out = io.BytesIO()
    np.save(out, a)
    assert out.getvalue() == open(sys.argv[1], "rb").read(), "not what numpy.save writes"
print("ok", len(a))
)";
  const Result r = command("/usr/bin/python3", {"-c", script, path("npy/trajectory.npy").string(),
                                                path("csv/trajectory.csv").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "ok 151\n") << r.err;
}

}  // namespace
