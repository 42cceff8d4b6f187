// The journal of a sweep in progress, so that no finished run is lost: its rows reach the disk
// while it runs (SIGKILL and preemption included), and `quadforce sweep --resume` continues
// from them. Two files in the output directory DIR, beside (never over) a complete sweep's:
//   DIR/results.partial.csv  results.csv's header, then the finished rows in run order,
//                            appended as they finish;
//   DIR/sweep.partial.yaml   the sweep (as sweep.yaml) with `results: complete: false`, the
//                            number of rows checkpointed and the CRC-32 of those bytes,
//                            rewritten (atomically) at each checkpoint.
// On resume, only the checkpointed rows are trusted (and checked); what follows them is run
// again. See docs/sweeps.md.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "quadforce/io/files.hpp"
#include "quadforce/sweep/sweep.hpp"
#include "quadforce/sweep/sweep_file.hpp"

namespace quadforce::sweep {

inline constexpr const char* kJournalCsv = "results.partial.csv";
inline constexpr const char* kJournalYaml = "sweep.partial.yaml";

/// The rows of an unfinished sweep that can be kept: results.csv's header and the first `rows`
/// runs of the shard, byte for byte.
struct KeptRows {
  std::string text;
  std::size_t rows = 0;
};

/// The rows of `csv_text` (a journal's results.partial.csv, named `csv_name` in messages) that
/// its checkpoint `record` (from `yaml_name`) vouches for: the header must be this sweep's, the
/// first record.rows records whole lines holding the shard's first runs in order, and those
/// bytes, header included, must have the CRC-32 record.crc32. Whatever follows (rows after the
/// checkpoint, a line cut short) is dropped. Throws SweepError saying what does not match.
KeptRows checkpointed_rows(const SweepPlan& plan, std::string_view csv_text,
                           const ResultsRecord& record, const std::string& csv_name,
                           const std::string& yaml_name);

/// Writes a sweep's journal into its output directory, claimed by `dir` (created and locked
/// against every other writer: io::OutputDir), which must outlive the journal.
class Journal {
 public:
  /// Opens DIR/results.partial.csv. Nothing is written yet. Throws io::OutputError.
  explicit Journal(const io::OutputDir& dir);
  /// Before start(): removes the file if the constructor created it, so that an error before
  /// the first run leaves nothing behind (`dir` removes the directories it created). After it:
  /// closes the journal, which stays for --resume.
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  const std::string& dir() const { return dir_; }
  std::string csv_path() const;
  std::string yaml_path() const;

  /// Begins the journal of `plan` (which must outlive it) with `kept` (the header and the rows
  /// kept; anything after them in the file is cut off) and checkpoints it.
  void start(const SweepPlan& plan, KeptRows kept);
  /// Adds the next row (in run order).
  void append(const RunOutcome& outcome);
  /// The rows appended reach the file (one write): they then survive the process. Checkpoints
  /// them too when the first rows since start() are there or `period` has passed since the last
  /// checkpoint.
  void flush(std::chrono::milliseconds period = std::chrono::milliseconds(1000));
  /// Flushes, syncs the file to the disk, then records the rows in sweep.partial.yaml (a new
  /// file renamed over the old one, so that it is always a whole checkpoint).
  void checkpoint();
  /// Removes both files, once the complete results are written elsewhere.
  void remove();

  /// results.csv's header and every row appended, as results.csv holds them.
  const std::string& text() const { return text_; }
  std::size_t rows() const { return rows_; }
  std::uint32_t crc32() const { return crc_; }
  std::size_t kept_rows() const { return kept_rows_; }

 private:
  void write_pending();

  std::string dir_;
  int fd_ = -1;
  bool created_file_ = false;
  const SweepPlan* plan_ = nullptr;
  std::string text_;
  std::size_t written_ = 0;  ///< bytes of text_ in the file
  std::size_t rows_ = 0;
  std::size_t kept_rows_ = 0;
  std::size_t checkpointed_ = 0;  ///< rows recorded in sweep.partial.yaml
  std::uint32_t crc_ = 0;         ///< of text_
  std::chrono::steady_clock::time_point last_checkpoint_{};
};

}  // namespace quadforce::sweep
