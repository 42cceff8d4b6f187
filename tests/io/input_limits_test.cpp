// The input limits of the scenario loader (docs/scenario-format.md#limits): step counts and
// periods, file size, YAML nesting, node count and documents, --set of a whole section, and
// the bounded echo of bad values. Each message names the origin, the line and what was wrong.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "quadforce/io/scenario_yaml.hpp"
#include "support/child_process.hpp"
#include "support/scenario_texts.hpp"
#include "support/text_assertions.hpp"

namespace {

using quadforce::io::load_scenario;
using quadforce::io::ScenarioError;
using quadforce::io::ScenarioSource;
using quadforce::testing_support::contains;
using quadforce::testing_support::starts_with;

constexpr const char* kOrigin = "cfg/test.yaml";

const std::string& kMinimal = quadforce::testing_support::kMinimalScenario;

std::optional<std::string> rejection(const std::string& text,
                                     const std::vector<std::string>& overrides = {}) {
  return quadforce::testing_support::error_message<ScenarioError>(
      [&] { load_scenario(ScenarioSource{kOrigin, text, "test"}, overrides); });
}

/// kMinimal with its line `key: ...` replaced by `key: value`.
std::string with_time(const std::string& key, const std::string& value) {
  std::string text = kMinimal;
  const auto at = text.find(key + ":");
  const auto end = text.find('\n', at);
  return text.replace(at, end - at, key + ": " + value);
}

TEST(InputLimits, AStepCountPastTheLimitIsRefusedFromTheFile) {
  const std::optional<std::string> m = rejection(with_time("duration", "1e9"));
  ASSERT_TRUE(m.has_value()) << "10^12 steps accepted";
  EXPECT_TRUE(starts_with(*m, "cfg/test.yaml:1: duration: expected at most 10000000000 physics "
                              "steps"));
  EXPECT_TRUE(contains(*m, "got 1000000000 s / 0.001 s = 1e+12 steps"));
}

TEST(InputLimits, AStepCountPastTheLimitIsRefusedFromASet) {
  // Beyond 2^63 steps: the count was cast to long long (undefined; -9223372036854775808).
  const std::optional<std::string> m = rejection(kMinimal, {"duration=1e20"});
  ASSERT_TRUE(m.has_value()) << "10^23 steps accepted";
  EXPECT_TRUE(starts_with(*m, "--set duration=1e20: duration: expected at most 10000000000 "
                              "physics steps"));
  // A count made too large by a finer physics_dt names physics_dt.
  const std::optional<std::string> dt =
      rejection(with_time("duration", "20000"), {"physics_dt=0.000001", "control_dt=0.000001"});
  ASSERT_TRUE(dt.has_value());
  EXPECT_TRUE(starts_with(*dt, "--set physics_dt=0.000001: physics_dt: expected at most "
                               "10000000000 physics steps"));
  EXPECT_TRUE(contains(*dt, "2e+10 steps"));
}

TEST(InputLimits, PeriodsOfMoreThanTheLimitOfStepsAreRefused) {
  const std::optional<std::string> c = rejection(with_time("control_dt", "1e300"));
  ASSERT_TRUE(c.has_value());
  EXPECT_TRUE(starts_with(*c, "cfg/test.yaml:3: control_dt: expected at most 10000000000 physics "
                              "steps"));
  const std::optional<std::string> o = rejection(kMinimal, {"output.dt=1e300"});
  ASSERT_TRUE(o.has_value());
  EXPECT_TRUE(starts_with(*o, "--set output.dt=1e300: output.dt: expected at most"));
}

TEST(InputLimits, DenormalAndAbsurdPhysicsStepsAreRefused) {
  for (const char* dt : {"5e-324", "1e-300", "1e-7", "2", "1e300"}) {
    const std::optional<std::string> m = rejection(kMinimal, {std::string("physics_dt=") + dt});
    ASSERT_TRUE(m.has_value()) << "physics_dt = " << dt << " accepted";
    EXPECT_TRUE(contains(*m, "physics_dt: expected a number in [1e-06, 1] (s"));
  }
  EXPECT_FALSE(rejection(with_time("duration", "0.001"), {"physics_dt=1e-6", "control_dt=1e-6"}));
}

TEST(InputLimits, ATextOverTheSizeLimitIsRefused) {
  std::string text = kMinimal;
  while (text.size() <= (1u << 20)) text += "# padding to pass the limit of one mebibyte\n";
  const std::optional<std::string> m = rejection(text);
  ASSERT_TRUE(m.has_value()) << "a text of " << text.size() << " bytes accepted";
  EXPECT_TRUE(starts_with(*m, "cfg/test.yaml: " + std::to_string(text.size()) +
                                  " bytes of YAML, more than the limit of 1048576 bytes"));
}

TEST(InputLimits, NestingDeeperThanTheLimitIsRefusedWithItsLine) {
  const auto nested = [](int depth) {
    return kMinimal + "description: " + std::string(static_cast<std::size_t>(depth), '[') +
           std::string(static_cast<std::size_t>(depth), ']') + "\n";
  };
  // 33 levels: ours; 3000: yaml-cpp's own guard said "bad file".
  for (const int depth : {33, 3000}) {
    const std::optional<std::string> m = rejection(nested(depth));
    ASSERT_TRUE(m.has_value());
    EXPECT_TRUE(starts_with(*m, "cfg/test.yaml:6: mappings and lists nested more than 32 levels"))
        << "depth " << depth;
  }
  // Block mappings nest too.
  std::string block = kMinimal + "envelope:\n";
  for (int i = 0; i < 40; ++i) {
    block += std::string(static_cast<std::size_t>(2 * i + 2), ' ') + "k:\n";
  }
  const std::optional<std::string> b = rejection(block);
  ASSERT_TRUE(b.has_value());
  EXPECT_TRUE(contains(*b, "nested more than 32 levels")) << *b;
  // 32 levels are within the limit: the error is then about the key.
  const std::optional<std::string> ok = rejection(nested(31));
  ASSERT_TRUE(ok.has_value());
  EXPECT_TRUE(contains(*ok, "description: expected a string")) << *ok;
}

TEST(InputLimits, MoreNodesThanTheLimitAreRefused) {
  std::string list = "[";
  for (int i = 0; i < 100'000; ++i) list += "0,";
  const std::optional<std::string> m = rejection(kMinimal + "description: " + list + "0]\n");
  ASSERT_TRUE(m.has_value());
  EXPECT_TRUE(starts_with(*m, "cfg/test.yaml:6: more than 100000 YAML nodes")) << *m;
}

TEST(InputLimits, AliasesCountAsWhatTheyRepeat) {
  // Ten levels of ten aliases each: 10^10 nodes in 300 bytes (a "billion laughs").
  std::string text = kMinimal + "x0: &a0 [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n";
  for (int i = 1; i <= 10; ++i) {
    const std::string n = std::to_string(i);
    const std::string prev = std::to_string(i - 1);
    text.append("x").append(n).append(": &a").append(n).append(" [");
    for (int k = 0; k < 10; ++k) text.append(k ? ", *a" : "*a").append(prev);
    text.append("]\n");
  }
  const std::optional<std::string> m = rejection(text);
  ASSERT_TRUE(m.has_value());
  EXPECT_TRUE(contains(*m, "more than 100000 YAML nodes")) << *m;
}

TEST(InputLimits, ASecondDocumentIsRefusedWithItsLine) {
  const std::optional<std::string> dots = rejection(kMinimal + "...\nvehicle: {mass: 2}\n");
  ASSERT_TRUE(dots.has_value()) << "the content after '...' was ignored";
  EXPECT_TRUE(starts_with(*dots, "cfg/test.yaml:7: a second YAML document")) << *dots;
  const std::optional<std::string> dashes = rejection(kMinimal + "---\nvehicle: {mass: 2}\n");
  ASSERT_TRUE(dashes.has_value()) << "the second document was ignored";
  EXPECT_TRUE(starts_with(*dashes, "cfg/test.yaml:6: a second YAML document")) << *dashes;
  // One document with its markers, and a comment after the end, are fine.
  EXPECT_FALSE(rejection("---\n" + kMinimal + "...\n# the end\n"));
}

TEST(InputLimits, SetValuesHaveTheSameLimits) {
  const std::optional<std::string> deep =
      rejection(kMinimal, {"vehicle.inertia=" + std::string(40, '[') + std::string(40, ']')});
  ASSERT_TRUE(deep.has_value());
  EXPECT_TRUE(contains(*deep, ": the value is refused: mappings and lists nested more than 32 "
                              "levels deep"));
  const std::optional<std::string> two = rejection(kMinimal, {"vehicle.mass=1\n---\n2"});
  ASSERT_TRUE(two.has_value()) << "the second document of a --set value was ignored";
  EXPECT_TRUE(starts_with(*two, "--set vehicle.mass=1\\n---\\n2: the value is refused: a second "
                                "YAML document"));
}

TEST(InputLimits, AnEmptySetOfASectionIsRefused) {
  const std::string text = kMinimal + "vehicle:\n  mass: 2.0\n";
  for (const char* empty : {"vehicle=", "vehicle=null", "vehicle=~"}) {
    const std::optional<std::string> m = rejection(text, {empty});
    ASSERT_TRUE(m.has_value()) << "--set " << empty << " reset the section silently";
    EXPECT_TRUE(starts_with(*m, std::string("--set ") + empty + ": vehicle: an empty value would "
                                "reset the whole section to its defaults"));
    EXPECT_TRUE(contains(*m, "--set vehicle.KEY=VALUE"));
    EXPECT_TRUE(contains(*m, "--set vehicle={}"));
  }
  const std::optional<std::string> rotor = rejection(kMinimal, {"vehicle.rotor="});
  ASSERT_TRUE(rotor.has_value());
  EXPECT_TRUE(starts_with(*rotor, "--set vehicle.rotor=: vehicle.rotor: an empty value would"));
  // The explicit form resets it.
  const quadforce::Scenario s = load_scenario(ScenarioSource{kOrigin, text, "t"}, {"vehicle={}"});
  EXPECT_EQ(s.plant.vehicle.mass_kg, 1.0);
  // In the file, an empty section keeps meaning "all defaults".
  EXPECT_FALSE(rejection(kMinimal + "vehicle:\n"));
}

TEST(InputLimits, ALongBadValueIsEchoedBounded) {
  const std::string huge(1'000'000, 'x');
  const std::optional<std::string> set = rejection(kMinimal, {"vehicle.mass=" + huge});
  ASSERT_TRUE(set.has_value());
  EXPECT_LT(set->size(), 600u) << set->substr(0, 600);
  EXPECT_TRUE(contains(*set, "... (1000013 bytes)"));  // the --set text
  EXPECT_TRUE(contains(*set, "... (1000000 bytes)"));  // the value
  const std::optional<std::string> file = rejection(kMinimal + "gravity: " + huge + "\n");
  ASSERT_TRUE(file.has_value());
  EXPECT_LT(file->size(), 400u) << file->substr(0, 400);
  EXPECT_TRUE(starts_with(*file, "cfg/test.yaml:6: gravity: expected a number >= 0 (m/s^2), got '"
                                 + std::string(60, 'x') + "... (1000000 bytes)'"));
  // Control characters are shown escaped.
  const std::optional<std::string> bell = rejection(kMinimal + "gravity: \"a\\x07b\"\n");
  ASSERT_TRUE(bell.has_value());
  EXPECT_TRUE(contains(*bell, "got 'a\\x07b'")) << *bell;
}

class ScenarioFile : public testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "qf-limits-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

std::optional<std::string> file_rejection(const std::string& path) {
  return quadforce::testing_support::error_message<ScenarioError>(
      [&] { quadforce::io::read_scenario_file(path); });
}

TEST_F(ScenarioFile, ReadErrorsCarryTheCause) {
  const std::string missing = (dir_ / "none.yaml").string();
  EXPECT_EQ(file_rejection(missing),
            missing + ": cannot read the scenario file: No such file or directory");
  EXPECT_EQ(file_rejection(dir_.string()),
            dir_.string() + ": cannot read the scenario file: Is a directory");
}

TEST_F(ScenarioFile, AFifoWithoutAWriterDoesNotHang) {
  // open() of a FIFO waits for a writer: `validate FIFO` hung. It now reads as empty.
  const std::string fifo = (dir_ / "fifo.yaml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::optional<std::string> m = quadforce::testing_support::error_message<ScenarioError>(
      [&] { load_scenario(quadforce::io::read_scenario_file(fifo)); });
  EXPECT_EQ(m, fifo + ": empty; expected a mapping of scenario keys");
}

TEST_F(ScenarioFile, AnUnreadableFileSaysPermissionDenied) {
  const std::string locked = (dir_ / "locked.yaml").string();
  std::ofstream(locked) << kMinimal;
  std::filesystem::permissions(locked, std::filesystem::perms::none);
  // Root reads any file: the read runs in a child that drops to nobody (who may enter dir_).
  std::filesystem::permissions(dir_, std::filesystem::perms::owner_all |
                                         std::filesystem::perms::others_exec);
  const int status = quadforce::testing_support::as_unprivileged_child([&] {
    return file_rejection(locked) == locked + ": cannot read the scenario file: Permission denied"
               ? 0
               : 1;
  });
  if (status == quadforce::testing_support::kCannotDropRoot) {
    GTEST_SKIP() << "cannot drop root privileges to see 'Permission denied'";
  }
  EXPECT_EQ(status, 0);
}

TEST_F(ScenarioFile, AnEndlessFileIsRefusedAtTheLimit) {
  // /dev/zero has no size to check first: it is read up to the limit and no further.
  EXPECT_EQ(file_rejection("/dev/zero"),
            "/dev/zero: the scenario file is larger than the limit of 1048576 bytes");
  const std::string big = (dir_ / "big.yaml").string();
  std::ofstream(big) << std::string((1u << 20) + 1, '#');
  EXPECT_EQ(file_rejection(big),
            big + ": the scenario file is larger than the limit of 1048576 bytes");
}

}  // namespace
