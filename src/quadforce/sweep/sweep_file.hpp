// sweep.yaml: a sweep with everything resolved, from which `quadforce sweep FILE` repeats it
// exactly, and which tells shards of one sweep apart from shards of another.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "quadforce/sweep/sweep.hpp"

namespace quadforce::sweep {

/// What a sweep.yaml records of the results.csv beside it (and a journal's sweep.partial.yaml
/// of its results.partial.csv): whether it holds every run of the sweep (or shard), how many
/// rows, and a checksum of its bytes. The checksum notices accidental damage and edits of the
/// rows; it is no signature (whoever edits the rows can write a new one).
struct ResultsRecord {
  bool complete = false;
  std::uint64_t rows = 0;   ///< rows after the header
  std::uint32_t crc32 = 0;  ///< CRC-32 (zlib's) of the header and those rows
  bool operator==(const ResultsRecord&) const = default;
};

/// zlib's CRC-32 of `bytes`, continuing from `crc` (0 to start).
std::uint32_t crc32_of(std::string_view bytes, std::uint32_t crc = 0);

/// Throws SweepError unless `results_csv`, the bytes of DIR/results.csv, is the file that the
/// record of DIR/sweep.yaml vouches for: its CRC-32, and (with `rows`) its number of rows after
/// the header. A file without a record (of an older quadforce) cannot be checked and is
/// refused too.
void check_results_record(const std::optional<ResultsRecord>& record, std::string_view results_csv,
                          const std::string& dir, bool rows);

/// The sweep.yaml text of a plan, with its results record (format in docs/sweeps.md).
std::string sweep_yaml(const SweepPlan& plan, const ResultsRecord& results);
/// The same for a definition whose base resolves to `base`.
std::string sweep_yaml(const SweepDefinition& definition, const Scenario& base,
                       const ResultsRecord& results);

/// Is `text` a sweep file (a YAML mapping with a `sweep_version` key)? False for anything
/// else, malformed YAML included.
bool is_sweep_file(const std::string& text);

/// A sweep file read.
struct SweepFile {
  SweepDefinition definition;
  Scenario base;  ///< what definition.base resolves to
  std::optional<ResultsRecord> results;  ///< absent in files of older versions
};

/// Reads a sweep file strictly: unknown, duplicate or missing keys, wrong types and bad values
/// are SweepErrors naming origin:line and the key. The base scenario must load (else
/// io::ScenarioError) and `scenario:` must be the scenario it resolves to.
SweepFile read_sweep_file(const std::string& text, const std::string& origin);
/// read_sweep_file's definition.
SweepDefinition parse_sweep_yaml(const std::string& text, const std::string& origin);

}  // namespace quadforce::sweep
