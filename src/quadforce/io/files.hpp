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

/// Writes all of `bytes` to the open file `fd`, again after a short write or EINTR; returns 0,
/// or the errno of the failure.
int write_all(int fd, std::string_view bytes);

/// Replaces the regular file `path`, or creates it, with one holding `bytes`, so that a reader
/// sees the old file or the whole new one, never a part. The bytes go to a new temporary file
/// in path's directory (".quadforce-tmp-" and 16 random letters, created with
/// O_CREAT|O_EXCL|O_NOFOLLOW: never an existing file, never a symbolic link's target; another
/// name on EEXIST), are flushed to the disk, and the temporary is renamed onto `path`. The
/// ending signals (SIGINT, SIGTERM, SIGHUP) are held meanwhile, and the temporary is removed
/// on every failure. Throws OutputError "PATH: ..." when `path` is (before the write, or just
/// before the rename) anything but a regular file: a directory, a symbolic link, a device, a
/// FIFO or a socket; when its name is one of this program's (".quadforce..."); or when a step
/// fails, with the system's reason.
void replace_file(const std::string& path, std::string_view bytes);

/// A file to write: its name and its bytes, which must stay valid during the call.
struct OutputFileView {
  std::string name;
  std::string_view content;
};

/// A file of a committed output, as listed in its manifest.
struct ManifestEntry {
  std::string name;
  std::uint64_t bytes = 0;
};

/// An output directory, claimed before the work that fills it and published all at once.
///
/// The constructor runs before the simulation, so that a bad directory fails in milliseconds:
/// it checks the path (each name at most NAME_MAX bytes, the whole under PATH_MAX, no
/// component a non-directory), creates the missing directories (remembering which), takes an
/// exclusive lock on DIR (flock on DIR/.quadforce.lock, which names the holder's pid and host),
/// removes the staging directories of dead writers, and makes its own staging directory inside
/// DIR (.quadforce-staging-PID-XXXXXX: on DIR's file system, so every final rename is
/// atomic). A second writer into DIR fails at its constructor, naming the holder.
///
/// commit() publishes the staged files: with Manifest::kReplace (a run) it removes
/// DIR/.quadforce-manifest.json, renames each file into place, removes the `stale` files of an
/// earlier run that its manifest listed (never a file no manifest of ours lists), and writes
/// a new manifest last (see read_output_manifest). With Manifest::kAdd (files made from the
/// run in DIR) the old manifest stays until the new one is renamed over it, so that a failed
/// commit leaves the run's manifest as it was. Without commit, the destructor removes the staging directory,
/// the lock file and the directories this object created (if empty), nothing else. The lock
/// is held until then, so a long job may write its own files (e.g. a checkpoint) at path().
class OutputDir {
 public:
  /// Whether the manifest lists only this commit's files (a run: files of an earlier run that
  /// it does not rewrite are no longer its files) or adds them to those already listed
  /// (figures drawn from the run in the same directory).
  enum class Manifest { kReplace, kAdd };

  /// kRemove: until destroyed, SIGINT, SIGTERM and SIGHUP remove this uncommitted output (an
  /// empty staging directory, the lock file, the directories created) and then end the
  /// process as the signal would: for a command that does not handle them itself (run,
  /// replay), so that a Ctrl-C during the simulation leaves nothing behind. One such
  /// OutputDir at a time. Either way, a commit holds these signals until it is done.
  enum class OnSignal { kDefault, kRemove };

  explicit OutputDir(std::string dir, OnSignal on_signal = OnSignal::kDefault);
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;
  ~OutputDir();

  /// DIR as given (for messages).
  const std::string& dir() const { return dir_; }
  /// The final path of file `name` in DIR ("DIR/name", one slash).
  std::string path(std::string_view name) const;
  /// The staging directory, where another process (the plot script) may write files to commit.
  std::string staging_path() const;
  /// The files DIR's manifest listed when DIR was claimed (none without a manifest): the
  /// files of our earlier commit, which a commit may supersede.
  const std::vector<ManifestEntry>& listed() const { return listed_; }
  /// Throws OutputError unless `name` in DIR is absent or a regular file (a commit replaces
  /// it by a rename): a directory, a symbolic link, a device, a FIFO or a socket is refused.
  void check_replaceable(std::string_view name) const;

  /// Writes one file into the staging directory.
  void stage(std::string_view name, std::string_view content);
  /// Stages `files`, then publishes every file in the staging directory (see the class
  /// comment) and releases DIR. Returns the names published: those staged here in order, then
  /// any others (written into staging_path() by another process) sorted.
  std::vector<std::string> commit(const std::vector<OutputFileView>& files,
                                  const std::vector<std::string>& stale = {},
                                  Manifest manifest = Manifest::kReplace);
  /// The same for files already in the staging directory.
  std::vector<std::string> commit_staged(const std::vector<std::string>& stale = {},
                                         Manifest manifest = Manifest::kReplace);

 private:
  struct Created {
    int parent_fd;
    std::string name;
  };
  void open_path();
  void lock();
  void make_staging();
  void release() noexcept;
  void remove_in_signal_handler() const noexcept;
  static void on_signal(int signal) noexcept;
  [[noreturn]] void fail(const std::string& why) const;

  std::string dir_;
  int dir_fd_ = -1;
  int lock_fd_ = -1;
  int staging_fd_ = -1;
  std::string staging_name_;
  std::vector<std::string> staged_;
  std::vector<Created> created_;  // outermost first
  std::vector<ManifestEntry> listed_;
  bool done_ = false;
  bool removed_on_signal_ = false;
};

/// One file made from a finished run (`quadforce export`, `quadforce view`), claimed at
/// construction, before the work, so that a bad or busy target fails at once. Nothing is
/// written unless write() is called.
/// - Without `out`: RUN_DIR/`name`, through RUN_DIR's lock, added to its manifest.
/// - `out` in an output directory of ours (it holds a manifest or a lock file: a run, a sweep):
///   the same, through that directory's lock and manifest; a file its manifest lists is
///   replaced only by one of the same kind (the same name suffix as `name`), so a run's
///   trajectory, scenario, summary or figures are never replaced by a log.
/// - Any other `out`: replace_file.
/// Either way `out` must be absent or a regular file, and not one of this program's names.
class RunDirFile {
 public:
  RunDirFile(const std::string& run_dir, std::string name, std::string out);
  /// Writes the file and returns its path. Throws OutputError.
  std::string write(std::string_view bytes);

 private:
  std::optional<OutputDir> dir_;  ///< the output directory written through, if any
  std::string name_;              ///< the file's name in dir_
  std::string out_;               ///< the plain file otherwise
};

/// DIR/.quadforce-manifest.json: the files of the last commit into DIR, written after them.
struct OutputManifest {
  std::string commit;  ///< unique to one commit: host, pid, time, random
  std::vector<ManifestEntry> files;
};

/// The manifest of `dir`, or nullopt if there is none (DIR is being written, or a write was
/// interrupted: its files are not a complete set). A reader that must not see a mix of two
/// commits reads the manifest, then the files, then the manifest again: the same `commit`
/// both times means the files are that commit's. Throws OutputError if it is malformed.
std::optional<OutputManifest> read_output_manifest(const std::string& dir);

/// Writes each (file name, content) into directory `dir`: an OutputDir and its commit.
void write_output_files(const std::string& dir,
                        const std::vector<std::pair<std::string, std::string>>& files);

/// The same, from contents held elsewhere (no copy); `stale`: files of an earlier run into
/// the same directory that the new files supersede, removed if they exist.
void write_output_file_views(const std::string& dir, const std::vector<OutputFileView>& files,
                             const std::vector<std::string>& stale = {});

}  // namespace quadforce::io
