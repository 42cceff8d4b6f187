// The MCAP writer (mcap_writer.hpp), written from the public specification.
#include "quadforce/io/mcap_writer.hpp"

#include <zlib.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace quadforce::io {

std::uint32_t mcap_crc32(std::string_view bytes, std::uint32_t crc) {
  uLong c = crc;
  // zlib takes a uInt length: feed very large inputs in pieces.
  while (!bytes.empty()) {
    const std::size_t n = std::min<std::size_t>(bytes.size(), std::numeric_limits<uInt>::max());
    c = crc32(c, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(n));
    bytes.remove_prefix(n);
  }
  return static_cast<std::uint32_t>(c);
}

namespace {

template <class T>
void put_le(std::string& out, T value) {
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    out.push_back(static_cast<char>(static_cast<std::uint8_t>(value >> (8 * i))));
  }
}

std::uint32_t checked_u32(std::size_t n, const char* what) {
  if (n > std::numeric_limits<std::uint32_t>::max()) {
    throw std::length_error(std::string("MCAP: ") + what + " is longer than 4 GiB");
  }
  return static_cast<std::uint32_t>(n);
}

void put_string(std::string& out, std::string_view s) {
  put_le<std::uint32_t>(out, checked_u32(s.size(), "a string"));
  out.append(s);
}

void put_bytes_u32(std::string& out, std::string_view s) { put_string(out, s); }

void put_string_map(std::string& out, const std::map<std::string, std::string>& m) {
  std::string entries;
  for (const auto& [k, v] : m) {
    put_string(entries, k);
    put_string(entries, v);
  }
  put_le<std::uint32_t>(out, checked_u32(entries.size(), "a map"));
  out.append(entries);
}

/// Appends one record: opcode, content length, content.
void put_record(std::string& out, McapOpcode op, std::string_view content) {
  out.push_back(static_cast<char>(op));
  put_le<std::uint64_t>(out, content.size());
  out.append(content);
}

std::string schema_content(std::uint16_t id, std::string_view name, std::string_view encoding,
                           std::string_view data) {
  std::string c;
  put_le<std::uint16_t>(c, id);
  put_string(c, name);
  put_string(c, encoding);
  put_bytes_u32(c, data);
  return c;
}

std::string channel_content(std::uint16_t id, std::uint16_t schema_id, std::string_view topic,
                            std::string_view encoding,
                            const std::map<std::string, std::string>& metadata) {
  std::string c;
  put_le<std::uint16_t>(c, id);
  put_le<std::uint16_t>(c, schema_id);
  put_string(c, topic);
  put_string(c, encoding);
  put_string_map(c, metadata);
  return c;
}

}  // namespace

McapWriter::McapWriter(std::string_view profile, std::string_view library) {
  out_.append(kMcapMagic);
  std::string c;
  put_string(c, profile);
  put_string(c, library);
  put_record(out_, McapOpcode::kHeader, c);
}

void McapWriter::check_open() const {
  if (finished_) throw std::logic_error("McapWriter: the file is already finished");
}

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding,
                                     std::string_view data) {
  check_open();
  if (schemas_.size() >= std::numeric_limits<std::uint16_t>::max()) {
    throw std::length_error("MCAP: more than 65535 schemas");
  }
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);
  schemas_.push_back({std::string(name), std::string(encoding), std::string(data)});
  put_record(out_, McapOpcode::kSchema, schema_content(id, name, encoding, data));
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, std::string_view topic,
                                      std::string_view message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  check_open();
  if (schema_id > schemas_.size()) {
    throw std::invalid_argument("MCAP: channel " + std::string(topic) + " names schema " +
                                std::to_string(schema_id) + ", which was not added");
  }
  if (channels_.size() > std::numeric_limits<std::uint16_t>::max()) {
    throw std::length_error("MCAP: more than 65536 channels");
  }
  const auto id = static_cast<std::uint16_t>(channels_.size());
  channels_.push_back({schema_id, std::string(topic), std::string(message_encoding), metadata, 0});
  put_record(out_, McapOpcode::kChannel,
             channel_content(id, schema_id, topic, message_encoding, metadata));
  return id;
}

void McapWriter::add_message(std::uint16_t channel_id, std::uint64_t time_ns,
                             std::string_view data) {
  check_open();
  if (channel_id >= channels_.size()) {
    throw std::invalid_argument("MCAP: message on channel " + std::to_string(channel_id) +
                                ", which was not added");
  }
  ChannelEntry& ch = channels_[channel_id];
  out_.push_back(static_cast<char>(McapOpcode::kMessage));
  put_le<std::uint64_t>(out_, 2 + 4 + 8 + 8 + data.size());
  put_le<std::uint16_t>(out_, channel_id);
  put_le<std::uint32_t>(out_, static_cast<std::uint32_t>(ch.messages));  // wraps, as MCAP allows
  put_le<std::uint64_t>(out_, time_ns);  // log_time
  put_le<std::uint64_t>(out_, time_ns);  // publish_time
  out_.append(data);
  ++ch.messages;
  first_time_ns_ = messages_ == 0 ? time_ns : std::min(first_time_ns_, time_ns);
  last_time_ns_ = messages_ == 0 ? time_ns : std::max(last_time_ns_, time_ns);
  ++messages_;
}

std::uint64_t McapWriter::message_count(std::uint16_t channel_id) const {
  if (channel_id >= channels_.size()) {
    throw std::invalid_argument("MCAP: no channel " + std::to_string(channel_id));
  }
  return channels_[channel_id].messages;
}

std::string McapWriter::finish() {
  check_open();
  finished_ = true;

  // DataEnd: the CRC of every byte from the start of the file to the end of the last record.
  {
    std::string c;
    put_le<std::uint32_t>(c, mcap_crc32(out_));
    put_record(out_, McapOpcode::kDataEnd, c);
  }

  // The summary section, one group per record kind; remember where each starts.
  struct Group {
    McapOpcode opcode;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  const std::uint64_t summary_start = out_.size();
  if (!schemas_.empty()) {
    const std::uint64_t start = out_.size();
    for (std::size_t i = 0; i < schemas_.size(); ++i) {
      const SchemaEntry& s = schemas_[i];
      put_record(out_, McapOpcode::kSchema,
                 schema_content(static_cast<std::uint16_t>(i + 1), s.name, s.encoding, s.data));
    }
    groups.push_back({McapOpcode::kSchema, start, out_.size() - start});
  }
  if (!channels_.empty()) {
    const std::uint64_t start = out_.size();
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      const ChannelEntry& ch = channels_[i];
      put_record(out_, McapOpcode::kChannel,
                 channel_content(static_cast<std::uint16_t>(i), ch.schema_id, ch.topic,
                                 ch.message_encoding, ch.metadata));
    }
    groups.push_back({McapOpcode::kChannel, start, out_.size() - start});
  }
  {
    const std::uint64_t start = out_.size();
    std::string c;
    put_le<std::uint64_t>(c, messages_);
    put_le<std::uint16_t>(c, static_cast<std::uint16_t>(schemas_.size()));
    put_le<std::uint32_t>(c, static_cast<std::uint32_t>(channels_.size()));
    put_le<std::uint32_t>(c, 0);  // attachments
    put_le<std::uint32_t>(c, 0);  // metadata records
    put_le<std::uint32_t>(c, 0);  // chunks
    put_le<std::uint64_t>(c, first_time_ns_);
    put_le<std::uint64_t>(c, last_time_ns_);
    std::string counts;
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      put_le<std::uint16_t>(counts, static_cast<std::uint16_t>(i));
      put_le<std::uint64_t>(counts, channels_[i].messages);
    }
    put_le<std::uint32_t>(c, checked_u32(counts.size(), "the channel message counts"));
    c.append(counts);
    put_record(out_, McapOpcode::kStatistics, c);
    groups.push_back({McapOpcode::kStatistics, start, out_.size() - start});
  }

  const std::uint64_t summary_offset_start = out_.size();
  for (const Group& g : groups) {
    std::string c;
    c.push_back(static_cast<char>(g.opcode));
    put_le<std::uint64_t>(c, g.start);
    put_le<std::uint64_t>(c, g.length);
    put_record(out_, McapOpcode::kSummaryOffset, c);
  }

  // Footer: its CRC covers the summary and summary offset sections and the footer's own
  // opcode, length and two offsets.
  out_.push_back(static_cast<char>(McapOpcode::kFooter));
  put_le<std::uint64_t>(out_, 8 + 8 + 4);
  put_le<std::uint64_t>(out_, summary_start);
  put_le<std::uint64_t>(out_, summary_offset_start);
  const std::uint32_t summary_crc =
      mcap_crc32(std::string_view(out_).substr(static_cast<std::size_t>(summary_start)));
  put_le<std::uint32_t>(out_, summary_crc);
  out_.append(kMcapMagic);
  return std::move(out_);
}

}  // namespace quadforce::io
