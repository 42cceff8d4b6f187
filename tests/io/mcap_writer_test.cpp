// The MCAP writer against the specification's byte layout (https://mcap.dev/spec): the magic,
// each record's opcode and uint64 content length, the string and map encodings, the message
// fields, the summary section and its offsets, and both CRCs recomputed here with zlib.
#include <gtest/gtest.h>

#include <zlib.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "quadforce/io/mcap_writer.hpp"

namespace {

using quadforce::io::kMcapMagic;
using quadforce::io::mcap_crc32;
using quadforce::io::McapOpcode;
using quadforce::io::McapWriter;

std::uint64_t le(std::string_view b, std::size_t at, std::size_t bytes) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < bytes; ++i) {
    v |= std::uint64_t{static_cast<unsigned char>(b[at + i])} << (8 * i);
  }
  return v;
}

std::uint32_t zlib_crc(std::string_view b) {
  return static_cast<std::uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(b.data()), static_cast<uInt>(b.size())));
}

struct Record {
  std::uint8_t opcode;
  std::size_t start;  ///< offset of the opcode byte in the file
  std::string_view content;
};

/// The records between the two magics, walked by their opcode and length fields alone.
std::vector<Record> records_of(std::string_view file) {
  EXPECT_EQ(file.substr(0, 8), kMcapMagic);
  EXPECT_EQ(file.substr(file.size() - 8), kMcapMagic);
  std::vector<Record> out;
  std::size_t at = 8;
  while (at < file.size() - 8) {
    const auto op = static_cast<std::uint8_t>(file[at]);
    const std::uint64_t len = le(file, at + 1, 8);
    EXPECT_LE(at + 9 + len, file.size() - 8) << "record at " << at << " runs past the end";
    out.push_back({op, at, file.substr(at + 9, len)});
    at += 9 + len;
  }
  EXPECT_EQ(at, file.size() - 8) << "the records do not end at the closing magic";
  return out;
}

std::vector<std::uint8_t> opcodes(const std::vector<Record>& rs) {
  std::vector<std::uint8_t> o;
  for (const Record& r : rs) o.push_back(r.opcode);
  return o;
}

TEST(McapCrc, IsZlibsCrc32WithTheStandardCheckValue) {
  // CRC-32/ISO-HDLC's check value: the CRC of the ASCII digits "123456789".
  EXPECT_EQ(mcap_crc32("123456789"), 0xCBF43926u);
  EXPECT_EQ(mcap_crc32(""), 0u);
  // Continued over pieces, the same as over the whole.
  EXPECT_EQ(mcap_crc32("6789", mcap_crc32("12345")), 0xCBF43926u);
}

TEST(McapWriter, AnEmptyFileIsHeaderDataEndStatisticsOffsetFooter) {
  McapWriter w("", "quadforce test");
  const std::string f = w.finish();
  const std::vector<Record> rs = records_of(f);
  ASSERT_EQ(opcodes(rs), (std::vector<std::uint8_t>{0x01, 0x0F, 0x0B, 0x0E, 0x02}));
  // Header: profile "" and library as uint32-prefixed strings.
  EXPECT_EQ(rs[0].content, std::string_view("\0\0\0\0\x0e\0\0\0quadforce test", 22));
  // DataEnd: the CRC of everything before it, magic included.
  EXPECT_EQ(le(rs[1].content, 0, 4), zlib_crc(std::string_view(f).substr(0, rs[1].start)));
  // Statistics: 8+2+4+4+4+4+8+8 bytes of counts and times, then an empty map.
  ASSERT_EQ(rs[2].content.size(), 42u + 4u);
  EXPECT_EQ(le(rs[2].content, 0, 8), 0u);   // messages
  EXPECT_EQ(le(rs[2].content, 42, 4), 0u);  // channel_message_counts: 0 bytes
  // Footer: 8 + 8 + 4 bytes.
  ASSERT_EQ(rs[4].content.size(), 20u);
  EXPECT_EQ(le(rs[4].content, 0, 8), rs[2].start);  // summary_start: the Statistics
  EXPECT_EQ(le(rs[4].content, 8, 8), rs[3].start);  // summary_offset_start
  EXPECT_EQ(f.size(), 8 + (9 + 22) + (9 + 4) + (9 + 46) + (9 + 17) + (9 + 20) + 8);
}

TEST(McapWriter, RecordsFieldsSummaryAndCrcsFollowTheSpecification) {
  McapWriter w("", "lib");
  const std::uint16_t schema = w.add_schema("foxglove.FrameTransform", "jsonschema", "{}");
  EXPECT_EQ(schema, 1u);  // 0 is "no schema"
  const std::uint16_t ch = w.add_channel(schema, "/tf", "json", {{"k", "v"}});
  EXPECT_EQ(ch, 0u);
  w.add_message(ch, 1'000'000'000u, R"({"a":1})");
  w.add_message(ch, 1'001'000'000u, R"({"a":2})");
  EXPECT_EQ(w.message_count(ch), 2u);
  const std::string f = w.finish();
  const std::vector<Record> rs = records_of(f);
  ASSERT_EQ(opcodes(rs), (std::vector<std::uint8_t>{0x01, 0x03, 0x04, 0x05, 0x05, 0x0F, 0x03,
                                                    0x04, 0x0B, 0x0E, 0x0E, 0x0E, 0x02}));
  // Schema: id uint16, name, encoding, data (uint32-prefixed).
  const std::string_view s = rs[1].content;
  EXPECT_EQ(le(s, 0, 2), 1u);
  EXPECT_EQ(le(s, 2, 4), 23u);
  EXPECT_EQ(s.substr(6, 23), "foxglove.FrameTransform");
  EXPECT_EQ(s.size(), 2 + (4 + 23) + (4 + 10) + (4 + 2));
  EXPECT_EQ(s.substr(s.size() - 2), "{}");
  // Channel: id, schema id, topic, message encoding, metadata map (byte length, then pairs).
  const std::string_view c = rs[2].content;
  EXPECT_EQ(le(c, 0, 2), 0u);
  EXPECT_EQ(le(c, 2, 2), 1u);
  EXPECT_EQ(c.substr(4, 7), std::string_view("\3\0\0\0/tf", 7));
  EXPECT_EQ(c.substr(11, 8), std::string_view("\4\0\0\0json", 8));
  EXPECT_EQ(le(c, 19, 4), 10u);  // one pair: (4 + 1) + (4 + 1) bytes
  EXPECT_EQ(c.size(), 23u + 10u);
  // Messages: channel id, sequence (0, 1), log time, publish time (ns), then the data.
  for (int i = 0; i < 2; ++i) {
    const std::string_view m = rs[3 + static_cast<std::size_t>(i)].content;
    EXPECT_EQ(le(m, 0, 2), 0u);
    EXPECT_EQ(le(m, 2, 4), static_cast<std::uint64_t>(i));
    EXPECT_EQ(le(m, 6, 8), 1'000'000'000u + static_cast<std::uint64_t>(i) * 1'000'000u);
    EXPECT_EQ(le(m, 14, 8), le(m, 6, 8));
    EXPECT_EQ(m.substr(22), i == 0 ? R"({"a":1})" : R"({"a":2})");
  }
  // DataEnd's CRC: bytes [0, DataEnd).
  EXPECT_EQ(le(rs[5].content, 0, 4), zlib_crc(std::string_view(f).substr(0, rs[5].start)));
  // The summary repeats the Schema and Channel records byte for byte.
  EXPECT_EQ(rs[6].content, rs[1].content);
  EXPECT_EQ(rs[7].content, rs[2].content);
  // Statistics: 2 messages, 1 schema, 1 channel, first and last log time, channel 0 -> 2.
  const std::string_view st = rs[8].content;
  EXPECT_EQ(le(st, 0, 8), 2u);
  EXPECT_EQ(le(st, 8, 2), 1u);
  EXPECT_EQ(le(st, 10, 4), 1u);
  EXPECT_EQ(le(st, 26, 8), 1'000'000'000u);
  EXPECT_EQ(le(st, 34, 8), 1'001'000'000u);
  EXPECT_EQ(le(st, 42, 4), 10u);
  EXPECT_EQ(le(st, 46, 2), 0u);
  EXPECT_EQ(le(st, 48, 8), 2u);
  // Summary Offsets: group opcode, start and length of each group, in summary order.
  const std::uint8_t groups[3] = {0x03, 0x04, 0x0B};
  for (std::size_t g = 0; g < 3; ++g) {
    const std::string_view o = rs[9 + g].content;
    ASSERT_EQ(o.size(), 17u);
    EXPECT_EQ(static_cast<std::uint8_t>(o[0]), groups[g]);
    EXPECT_EQ(le(o, 1, 8), rs[6 + g].start);
    EXPECT_EQ(le(o, 9, 8), 9 + rs[6 + g].content.size());
  }
  // Footer: offsets of the summary and of the summary offsets; its CRC covers the summary
  // through the footer's own opcode, length and offsets (all but the CRC field).
  const Record& footer = rs[12];
  EXPECT_EQ(le(footer.content, 0, 8), rs[6].start);
  EXPECT_EQ(le(footer.content, 8, 8), rs[9].start);
  const std::size_t summary_start = rs[6].start;
  const std::size_t crc_end = footer.start + 1 + 8 + 16;
  EXPECT_EQ(le(footer.content, 16, 4),
            zlib_crc(std::string_view(f).substr(summary_start, crc_end - summary_start)));
}

TEST(McapWriter, RefusesUnknownIdsAndUseAfterFinish) {
  McapWriter w("", "lib");
  EXPECT_THROW(w.add_channel(1, "/x", "json"), std::invalid_argument);  // no schema 1 yet
  EXPECT_THROW(w.add_message(0, 0, "{}"), std::invalid_argument);      // no channel 0 yet
  const std::uint16_t ch = w.add_channel(0, "/schemaless", "json");
  w.add_message(ch, 5, "{}");
  (void)w.finish();
  EXPECT_THROW(w.add_message(ch, 6, "{}"), std::logic_error);
  EXPECT_THROW((void)w.finish(), std::logic_error);
}

}  // namespace
