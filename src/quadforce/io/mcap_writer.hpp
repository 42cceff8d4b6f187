// A small writer of MCAP files (https://mcap.dev/spec, format version 0): the unchunked layout.
//
//   magic, Header, { Schema | Channel | Message }*, DataEnd(data section CRC-32),
//   summary: Schema*, Channel*, Statistics, summary offsets: one Summary Offset per group,
//   Footer(summary start, summary offset start, summary CRC-32), magic.
//
// Every record is opcode (uint8), content length (uint64) and content; integers are
// little-endian; a string is a uint32 byte length and its bytes; a map a uint32 byte length and
// its entries. The file is collected in memory and returned whole by finish(), so that nothing
// reaches the disk unless it is complete. Schemas and channels are written into the data section
// when added (before their first message) and repeated in the summary.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace quadforce::io {

/// The 8 bytes that start and end every MCAP file: 0x89 "MCAP" '0' "\r\n".
inline constexpr std::string_view kMcapMagic{"\x89MCAP0\r\n", 8};

/// Record opcodes of the MCAP specification (those this writer writes).
enum class McapOpcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// CRC-32 (ISO-HDLC, the one of zlib and of MCAP) of `bytes`, continuing from `crc`.
std::uint32_t mcap_crc32(std::string_view bytes, std::uint32_t crc = 0);

class McapWriter {
 public:
  /// Starts the file: magic and the Header record (`profile` "" for none, `library` names the
  /// writer, e.g. "quadforce 0.1.0").
  McapWriter(std::string_view profile, std::string_view library);

  /// Adds a Schema record; returns its id (1, 2, ...; 0 means "no schema" in MCAP).
  /// `encoding`: e.g. "jsonschema"; `data`: the schema document.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding,
                           std::string_view data);
  /// Adds a Channel record; returns its id (0, 1, ...). `schema_id`: an id add_schema returned,
  /// or 0 for schemaless messages. `message_encoding`: e.g. "json".
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic,
                            std::string_view message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// Adds a Message record on `channel_id` with log and publish time `time_ns` (ns since an
  /// epoch; here the run's start); its sequence number is the channel's message count so far.
  /// Throws std::invalid_argument for an unknown channel.
  void add_message(std::uint16_t channel_id, std::uint64_t time_ns, std::string_view data);

  /// Ends the file (DataEnd, summary, summary offsets, Footer, magic) and returns its bytes.
  /// The writer is then spent: any further call throws std::logic_error.
  std::string finish();

  /// Messages so far on a channel.
  std::uint64_t message_count(std::uint16_t channel_id) const;

 private:
  struct SchemaEntry {
    std::string name, encoding, data;
  };
  struct ChannelEntry {
    std::uint16_t schema_id;
    std::string topic, message_encoding;
    std::map<std::string, std::string> metadata;
    std::uint64_t messages = 0;
  };
  void check_open() const;

  std::string out_;
  std::vector<SchemaEntry> schemas_;    // id = index + 1
  std::vector<ChannelEntry> channels_;  // id = index
  std::uint64_t messages_ = 0;
  std::uint64_t first_time_ns_ = 0;
  std::uint64_t last_time_ns_ = 0;
  bool finished_ = false;
};

}  // namespace quadforce::io
