// Whole-file reads, and output written all-or-nothing.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace quadforce::io {

class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file that cannot be read, or is over its size limit. what() is the whole message.
class FileReadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The bytes of the file at `path`, read a chunk at a time and never more than `max_bytes`
/// (so that /dev/zero or a FIFO cannot grow memory without end). Throws FileReadError:
/// "PATH: cannot read the WHAT: CAUSE" with the system's reason (errno: "No such file or
/// directory", "Permission denied", "Is a directory"), or "PATH: the WHAT is larger than the
/// limit of N bytes". `what` names the file's role, e.g. "scenario file".
std::string read_text_file(const std::string& path, std::uint64_t max_bytes, std::string_view what);

/// The file's bytes without a size limit, or nullopt if it cannot be opened or read (the cause
/// is lost: prefer the form above).
std::optional<std::string> read_text_file(const std::string& path);

/// Writes each (file name, content) into directory `dir`. All files are first written into the
/// staging directory `dir.partial`; a new `dir` then appears by one rename, complete or not at
/// all, and into an existing `dir` the files are moved one rename each. A failure while writing
/// removes the staging directory and leaves `dir` as it was.
void write_output_files(const std::string& dir,
                        const std::vector<std::pair<std::string, std::string>>& files);

/// A file to write: its name and its bytes, which must stay valid during the call.
struct OutputFileView {
  std::string name;
  std::string_view content;
};

/// The same, from contents held elsewhere (no copy). Then, if all went well, the files named in
/// `stale` are removed from `dir` (those that exist): outputs of an earlier run into the same
/// directory that the new files supersede.
void write_output_file_views(const std::string& dir, const std::vector<OutputFileView>& files,
                             const std::vector<std::string>& stale = {});

}  // namespace quadforce::io
