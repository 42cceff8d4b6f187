// Whole-file reads, and output written all-or-nothing.
#pragma once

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

/// The file's bytes, or nullopt if it cannot be opened or read.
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
