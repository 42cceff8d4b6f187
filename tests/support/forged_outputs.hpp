// Outputs edited after quadforce wrote them, with the records that vouch for them rewritten to
// match, as someone who edits a run by hand and fakes our manifest would. The readers' own
// checks of the bytes (a bad number, a missing column) are tested on such directories: an edit
// without them is refused earlier, by the manifest's sizes or the sweep's CRC-32.
#pragma once

#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include <fmt/format.h>

#include "support/command_fixture.hpp"

namespace quadforce::testing_support {

/// Rewrites DIR/.quadforce-manifest.json so that each file it lists has its present size.
inline void relist(const fs::path& dir) {
  const fs::path manifest = dir / ".quadforce-manifest.json";
  std::string text = read_file(manifest);
  const std::string name_key = "\"name\": \"";
  const std::string bytes_key = "\"bytes\": ";
  for (std::size_t at = text.find(name_key); at != std::string::npos;
       at = text.find(name_key, at + 1)) {
    const std::size_t begin = at + name_key.size();
    const std::string name = text.substr(begin, text.find('"', begin) - begin);
    const std::size_t number = text.find(bytes_key, begin) + bytes_key.size();
    const std::size_t end = text.find_first_not_of("0123456789", number);
    text.replace(number, end - number, std::to_string(fs::file_size(dir / name)));
  }
  write_file(manifest, text);
}

/// Rewrites the CRC-32 that DIR/sweep.yaml records of DIR/results.csv to match its bytes, then
/// relists DIR.
inline void reseal_sweep(const fs::path& dir) {
  const std::string csv = read_file(dir / "results.csv");
  const auto crc = static_cast<std::uint32_t>(
      ::crc32_z(0, reinterpret_cast<const Bytef*>(csv.data()), csv.size()));
  std::string yaml = read_file(dir / "sweep.yaml");
  const std::string key = "crc32: \"";
  const std::size_t at = yaml.find(key) + key.size();
  yaml.replace(at, 8, fmt::format("{:08x}", crc));
  write_file(dir / "sweep.yaml", yaml);
  relist(dir);
}

}  // namespace quadforce::testing_support
