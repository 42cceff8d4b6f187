// parse_rotor_inputs: the open-loop table t,F_F,F_B,F_R,F_L of `quadforce replay`.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <unistd.h>

#include "quadforce/io/rotor_inputs_csv.hpp"
#include "support/text_assertions.hpp"

namespace {

using quadforce::RotorInputRow;
using quadforce::Vec4;
using quadforce::io::InputError;
using quadforce::io::parse_rotor_inputs;

using quadforce::testing_support::contains;

constexpr const char* kOrigin = "in/rotors.csv";

std::optional<std::string> rejection(const std::string& text) {
  return quadforce::testing_support::error_message<InputError>(
      [&] { parse_rotor_inputs(text, kOrigin); });
}

/// The message starts with "origin:LINE: " and contains `part`.
void expect_rejected(const std::string& text, int line, const std::string& part) {
  const std::optional<std::string> m = rejection(text);
  ASSERT_TRUE(m.has_value()) << "accepted:\n" << text;
  const std::string prefix = std::string(kOrigin) + ":" + std::to_string(line) + ": ";
  EXPECT_EQ(m->rfind(prefix, 0), 0u) << "expected the prefix '" << prefix << "' in: " << *m;
  EXPECT_NE(m->find(part), std::string::npos) << "'" << part << "' not in: " << *m;
}

const std::string kHeader = "t,F_F,F_B,F_R,F_L\n";

TEST(RotorInputsCsv, ValidTable) {
  const std::vector<RotorInputRow> rows = parse_rotor_inputs(
      "t,F_F,F_B,F_R,F_L\n"
      "0,2.4525,2.4525,2.4525,2.4525\n"
      "0.5,1,2,3,4\n"
      "1.25,-0.5,1e-3,3.5E1,0\n",
      kOrigin);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].t_s, 0.0);
  EXPECT_EQ(rows[0].rotor_forces_N, Vec4(2.4525, 2.4525, 2.4525, 2.4525));
  EXPECT_EQ(rows[1].t_s, 0.5);
  EXPECT_EQ(rows[1].rotor_forces_N, Vec4(1, 2, 3, 4));  // column order F_F, F_B, F_R, F_L
  EXPECT_EQ(rows[2].t_s, 1.25);
  EXPECT_EQ(rows[2].rotor_forces_N, Vec4(-0.5, 1e-3, 35.0, 0.0));
}

TEST(RotorInputsCsv, SpacesCrlfAndBlankLines) {
  const std::vector<RotorInputRow> rows = parse_rotor_inputs(
      "\r\n"
      "  t , F_F,\tF_B , F_R , F_L \r\n"
      "\r\n"
      " 0 , 1.5 , 1.5 ,\t1.5 , 1.5\r\n"
      "   \r\n"
      "0.25,1,2,3,4\r\n"
      "\n",
      kOrigin);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].t_s, 0.0);
  EXPECT_EQ(rows[0].rotor_forces_N, Vec4(1.5, 1.5, 1.5, 1.5));
  EXPECT_EQ(rows[1].t_s, 0.25);
  EXPECT_EQ(rows[1].rotor_forces_N, Vec4(1, 2, 3, 4));

  // Without a final newline too.
  EXPECT_EQ(parse_rotor_inputs(kHeader + "0,1,1,1,1", kOrigin).size(), 1u);
}

TEST(RotorInputsCsv, NumbersAreParsedExactly) {
  const std::vector<RotorInputRow> rows =
      parse_rotor_inputs(kHeader + "0,0.1,0.30000000000000004,2.4525,1e-300\n", kOrigin);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].rotor_forces_N[0], 0.1);
  EXPECT_EQ(rows[0].rotor_forces_N[1], 0.1 + 0.2);
  EXPECT_EQ(rows[0].rotor_forces_N[2], 2.4525);
  EXPECT_EQ(rows[0].rotor_forces_N[3], 1e-300);
}

TEST(RotorInputsCsv, WrongHeader) {
  expect_rejected("t,F_F,F_B,F_L,F_R\n0,1,1,1,1\n", 1, "expected the header 't,F_F,F_B,F_R,F_L'");
  expect_rejected("0,1,1,1,1\n", 1, "got '0,1,1,1,1'");
  expect_rejected("\n\n# comment\nt,F_F,F_B,F_R,F_L\n0,1,1,1,1\n", 3, "expected the header");
  expect_rejected("t,F_F,F_B,F_R,F_L,extra\n0,1,1,1,1\n", 1, "expected the header");
}

TEST(RotorInputsCsv, WrongFieldCount) {
  expect_rejected(kHeader + "0,1,1,1,1\n0.5,1,1,1\n", 3, "expected 5 comma-separated numbers");
  expect_rejected(kHeader + "0,1,1,1,1\n0.5,1,1,1\n", 3, "got 4 fields");
  expect_rejected(kHeader + "0,1,1,1,1,1\n", 2, "got 6 fields");
  expect_rejected(kHeader + "0 1 1 1 1\n", 2, "got 1 fields");
}

TEST(RotorInputsCsv, NotANumber) {
  expect_rejected(kHeader + "0,1,x,1,1\n", 2, "column F_B: expected a finite number (N), got 'x'");
  expect_rejected(kHeader + "0,1,1,1,1N\n", 2, "column F_L: expected a finite number (N), got '1N'");
  expect_rejected(kHeader + "zero,1,1,1,1\n", 2, "column t: expected a finite number (s), got 'zero'");
  expect_rejected(kHeader + "0,1,,1,1\n", 2, "column F_B: expected a finite number (N), got ''");
  expect_rejected(kHeader + "0,1,1,1,\n", 2, "column F_L: expected a finite number (N), got ''");
  expect_rejected(kHeader + "0,1,1 2,1,1\n", 2, "column F_B: expected a finite number (N), got '1 2'");
}

TEST(RotorInputsCsv, NonFinite) {
  expect_rejected(kHeader + "0,inf,1,1,1\n", 2, "column F_F: expected a finite number");
  expect_rejected(kHeader + "0,1,-inf,1,1\n", 2, "column F_B: expected a finite number");
  expect_rejected(kHeader + "0,1,1,nan,1\n", 2, "column F_R: expected a finite number");
  expect_rejected(kHeader + "0,1,1,1,1e999\n", 2, "column F_L: expected a finite number");
  expect_rejected(kHeader + "0,1,1,1,1\nnan,1,1,1,1\n", 3, "column t: expected a finite number");
}

TEST(RotorInputsCsv, FirstRowNotAtTimeZero) {
  expect_rejected(kHeader + "0.1,1,1,1,1\n", 2, "column t: the first row must be at t = 0 s, got 0.1 s");
  expect_rejected("\n" + kHeader + "\n-1,1,1,1,1\n", 4, "the first row must be at t = 0 s");
}

TEST(RotorInputsCsv, TimesNotIncreasing) {
  expect_rejected(kHeader + "0,1,1,1,1\n0.5,1,1,1,1\n0.5,2,2,2,2\n", 4,
                  "column t: expected a time after 0.5 s, got 0.5 s");
  expect_rejected(kHeader + "0,1,1,1,1\n0.5,1,1,1,1\n\n0.25,2,2,2,2\n", 5,
                  "expected a time after 0.5 s, got 0.25 s");
}

TEST(RotorInputsCsv, EmptyAndHeaderOnly) {
  for (const std::string text : {"", "\n", "\r\n \r\n"}) {
    const std::optional<std::string> m = rejection(text);
    ASSERT_TRUE(m.has_value());
    EXPECT_EQ(m->rfind(std::string(kOrigin) + ": empty; expected the header 't,F_F,F_B,F_R,F_L'", 0),
              0u)
        << *m;
  }
  const std::optional<std::string> header_only = rejection(kHeader + "\n");
  ASSERT_TRUE(header_only.has_value());
  EXPECT_EQ(header_only->rfind(std::string(kOrigin) + ": no rows after the header", 0), 0u)
      << *header_only;
}

TEST(RotorInputsCsv, ReadFromAFile) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("quadforce-rotor-inputs-" + std::to_string(::getpid()) + ".csv");
  {
    std::ofstream out(path, std::ios::binary);
    out << kHeader << "0,1,2,3,4\n0.5,x,1,1,1\n";
  }
  try {
    quadforce::io::read_rotor_inputs(path.string());
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path.string() + ":3: column F_F", 0), 0u) << e.what();
  }
  std::filesystem::remove(path);
  try {
    quadforce::io::read_rotor_inputs(path.string());
    ADD_FAILURE() << "read a missing file";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              path.string() + ": cannot read the rotor input file: No such file or directory");
  }
}

TEST(RotorInputsCsv, AnEndlessFileIsRefusedAtTheLimit) {
  // Read up to the limit of 256 MiB and no further (it grew memory until killed).
  try {
    quadforce::io::read_rotor_inputs("/dev/zero");
    ADD_FAILURE() << "read /dev/zero";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "/dev/zero: the rotor input file is larger than the limit of 268435456 bytes");
  }
}

TEST(RotorInputsCsv, AUtf8ByteOrderMarkIsAccepted) {
  // Spreadsheets write one before the header; it was reported as a header mismatch whose two
  // texts looked the same.
  const std::vector<RotorInputRow> rows =
      parse_rotor_inputs("\xEF\xBB\xBF" + kHeader + "0,1,2,3,4\n", kOrigin);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].rotor_forces_N, Vec4(1, 2, 3, 4));
  // Anywhere else it is no part of the header.
  expect_rejected("\n\xEF\xBB\xBF" + kHeader + "0,1,2,3,4\n", 2,
                  "got '\\xef\\xbb\\xbft,F_F,F_B,F_R,F_L'");
}

TEST(RotorInputsCsv, AHeaderMismatchShowsInvisibleBytes) {
  // A zero-width space and a control character, escaped so that the difference can be seen.
  expect_rejected("t,F_F,F_B,\xE2\x80\x8B" "F_R,F_L\n0,1,1,1,1\n", 1,
                  "got 't,F_F,F_B,\\xe2\\x80\\x8bF_R,F_L'");
  expect_rejected("t,F_F,F_B,F_R,F_L\x01\n0,1,1,1,1\n", 1, "got 't,F_F,F_B,F_R,F_L\\x01'");
}

TEST(RotorInputsCsv, ALongBadValueIsEchoedBounded) {
  const std::string huge(10'000'000, '7');
  const std::optional<std::string> m = rejection(kHeader + "0,1,1,1,1\n1,1,1,1," + huge + "x\n");
  ASSERT_TRUE(m.has_value());
  EXPECT_LT(m->size(), 300u) << m->substr(0, 300);
  EXPECT_TRUE(contains(*m, "got '" + std::string(60, '7') + "... (10000001 bytes)'")) << *m;
  const std::optional<std::string> header = rejection(huge + "\n");
  ASSERT_TRUE(header.has_value());
  EXPECT_LT(header->size(), 300u) << header->substr(0, 300);
}

}  // namespace
