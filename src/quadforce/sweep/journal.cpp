#include "quadforce/sweep/journal.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <unistd.h>

namespace quadforce::sweep {
namespace {

namespace fs = std::filesystem;

std::string errno_text(int error = errno) { return std::strerror(error); }

}  // namespace

KeptRows checkpointed_rows(const SweepPlan& plan, std::string_view csv_text,
                           const ResultsRecord& record, const std::string& csv_name,
                           const std::string& yaml_name) {
  const std::string header = results_csv_header(plan.definition());
  if (csv_text.substr(0, header.size()) != header) {
    throw SweepError(fmt::format("{}: its header is not that of the sweep in {}; remove both "
                                 "files to start the sweep again",
                                 csv_name, yaml_name));
  }
  const std::vector<std::size_t> runs = plan.runs();
  if (record.rows > runs.size()) {
    throw SweepError(fmt::format("{}: results: rows: {}, but this sweep (or shard) has {} runs",
                                 yaml_name, record.rows, runs.size()));
  }
  std::size_t end = header.size();
  const std::vector<std::string_view> records = csv_records(csv_text.substr(end));
  for (std::size_t k = 0; k < record.rows; ++k) {
    if (k >= records.size() || records[k].back() != '\n') {
      throw SweepError(fmt::format("{}: {} whole rows, but {} records {} checkpointed (the file "
                                   "was cut short or changed); remove both files to start the "
                                   "sweep again",
                                   csv_name, k, yaml_name, record.rows));
    }
    end += records[k].size();
  }
  const std::string_view kept = csv_text.substr(0, end);
  if (crc32_of(kept) != record.crc32) {
    throw SweepError(fmt::format(
        "{}: its first {} rows do not match the CRC-32 in {} (the file was changed or damaged); "
        "remove both files to start the sweep again",
        csv_name, record.rows, yaml_name));
  }
  // The checksum vouches for the bytes; the runs must also be the shard's first ones.
  for (std::size_t k = 0; k < record.rows; ++k) {
    if (run_of_record(records[k]) != runs[k]) {
      throw SweepError(
          fmt::format("{}: row {} should be run {}", csv_name, k + 2, runs[k]));
    }
  }
  return KeptRows{std::string(kept), record.rows};
}

Journal::Journal(const io::OutputDir& dir) : dir_(dir.dir()) {
  // No lock of its own: `dir` holds DIR's, so no other quadforce process writes here.
  const std::string path = csv_path();
  std::error_code ec;
  created_file_ = !fs::exists(path, ec);
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw io::OutputError(fmt::format("{}: cannot open {}: {}", dir_, kJournalCsv, errno_text()));
  }
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
  if (plan_ == nullptr && created_file_) {
    std::error_code ignored;
    fs::remove(csv_path(), ignored);
  }
}

std::string Journal::csv_path() const { return (fs::path(dir_) / kJournalCsv).string(); }
std::string Journal::yaml_path() const { return (fs::path(dir_) / kJournalYaml).string(); }

void Journal::start(const SweepPlan& plan, KeptRows kept) {
  plan_ = &plan;
  text_ = std::move(kept.text);
  rows_ = kept.rows;
  kept_rows_ = kept.rows;
  crc_ = crc32_of(text_);
  if (::ftruncate(fd_, 0) != 0 || ::lseek(fd_, 0, SEEK_SET) != 0) {
    throw io::OutputError(fmt::format("{}: cannot truncate: {}", csv_path(), errno_text()));
  }
  written_ = 0;
  checkpointed_ = rows_;
  checkpoint();
}

void Journal::append(const RunOutcome& outcome) {
  const std::string row = results_row(*plan_, outcome);
  text_ += row;
  crc_ = crc32_of(row, crc_);
  ++rows_;
}

void Journal::write_pending() {
  if (written_ < text_.size()) {
    if (const int error = io::write_all(fd_, std::string_view(text_).substr(written_))) {
      throw io::OutputError(fmt::format("{}: cannot write: {}", csv_path(), errno_text(error)));
    }
    written_ = text_.size();
  }
}

void Journal::flush(std::chrono::milliseconds period) {
  write_pending();
  if (rows_ == checkpointed_) return;
  // The first rows since start() at once (so that even an early kill keeps them), then at
  // most once a period: a checkpoint costs a sync and a small rewrite.
  if (checkpointed_ == kept_rows_ || std::chrono::steady_clock::now() - last_checkpoint_ >= period) {
    checkpoint();
  }
}

void Journal::checkpoint() {
  write_pending();
  // The rows are on the disk before the record that vouches for them, so that any record on
  // the disk (after a crash too) describes a prefix of the file.
  if (::fdatasync(fd_) != 0) {
    throw io::OutputError(fmt::format("{}: cannot sync: {}", csv_path(), errno_text()));
  }
  const std::string record = sweep_yaml(*plan_, ResultsRecord{false, rows_, crc_});
  io::replace_file(yaml_path(), record);
  checkpointed_ = rows_;
  last_checkpoint_ = std::chrono::steady_clock::now();
}

void Journal::remove() {
  // The record first: a journal file without its record holds nothing trusted.
  std::error_code ec;
  fs::remove(yaml_path(), ec);
  if (ec) throw io::OutputError(fmt::format("{}: cannot remove: {}", yaml_path(), ec.message()));
  fs::remove(csv_path(), ec);
  if (ec) throw io::OutputError(fmt::format("{}: cannot remove: {}", csv_path(), ec.message()));
}

}  // namespace quadforce::sweep
