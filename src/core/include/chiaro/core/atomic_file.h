// chiaro — atomic file output.
//
// Every file chiaro writes goes through here: the content is written to a temporary file
// in the destination's folder, then renamed over the destination. A failure (or an
// exception from the writer) removes the temporary file, so no partial output remains.
// A result of several files goes through a FileSet: all are written, then all renamed.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace chiaro {

/// A temporary path next to `path`, keeping its extension (so format detection by
/// extension still works): "dir/.name.tmp-<host>-<pid>-<n>.ext" (<host>: this machine's
/// short host name, '-' written as '_'), so a later run can tell whose it was.
std::string temporary_path_for(const std::string& path);

/// Temporaries of another host older than this are taken as left by a dead process.
inline constexpr long kStaleTemporarySeconds = 3600;

/// Removes the temporary files that temporary_path_for(p) gave, for each p of `paths`, and
/// that a process killed before its rename left behind (SIGKILL, a node lost): those of
/// this host whose process no longer runs, and those of another host that were last
/// modified more than kStaleTemporarySeconds ago. A live process's temporaries (an
/// overlapping run writing the same frames) are never touched. Each folder is listed once;
/// errors (a folder missing or unreadable) are ignored. Returns how many were removed.
/// For frame sequences: call it over a run's frames before the first one (render farms).
std::size_t remove_stale_temporaries(const std::vector<std::string>& paths);

/// Calls `write(tmp)` and renames tmp to `path`. Throws chiaro::Error (Io) naming `path`
/// if the rename fails, (Input) if `path` exists and is not a regular file; removes tmp on
/// any failure and rethrows.
void write_atomically(const std::string& path, const std::function<void(const std::string& tmp)>& write);

/// Writes `content` to `path` atomically.
void write_text_file(const std::string& path, const std::string& content);

/// Throws chiaro::Error (Input) naming `path` unless it names an existing regular file
/// (symbolic links followed): "cannot read 'x': no such file", "...: is a directory",
/// "...: not a regular file (a FIFO)" (a device, socket). Every reader of the library
/// calls it before it opens a file, so a FIFO is refused instead of blocking forever and a
/// device instead of being read without end. `what` prefixes the path ("image", "mesh").
void require_regular_file(const std::string& path, const std::string& what = "");

/// Throws chiaro::Error (Input) naming `path` if it exists and is not a regular file (a
/// device such as /dev/full, a FIFO, a socket, a folder): an output is written to a
/// temporary file and renamed over its destination, which would replace the special file
/// with a regular one. Called by require_writable, write_atomically and FileSet::stage.
void require_output_replaceable(const std::string& path);

/// The most read_text_file reads by default (PATTERN.json, .cbrt, hashed inputs).
inline constexpr std::size_t kMaxTextFileBytes = std::size_t(1) << 30;

/// Reads a whole file of at most `max_bytes`; throws chiaro::Error naming `path` if it
/// cannot be read, is larger, or is not a regular file (require_regular_file).
std::string read_text_file(const std::string& path, std::size_t max_bytes = kMaxTextFileBytes);

/// Throws chiaro::Error naming `path` if a file could not be created there (its folder is
/// missing or not writable, or the path exists and is not a regular file: a folder, a
/// device, a FIFO). Call before long work.
void require_writable(const std::string& path);

/// The files of one result, written together or not at all. stage() writes a file to its
/// temporary path next to the destination (through any writer, which is given the
/// temporary path); commit() renames every staged file into place. If a stage fails, or
/// the set is destroyed without commit (an exception on the way), every temporary file is
/// removed and no destination is touched. Only the renames are left to commit(): they do
/// not fail in practice, as each temporary file is in its destination's folder.
class FileSet {
 public:
  FileSet() = default;
  FileSet(const FileSet&) = delete;
  FileSet& operator=(const FileSet&) = delete;
  ~FileSet();

  /// Calls `write(tmp)`. An error naming tmp is rethrown naming `path`. Refuses a `path`
  /// that exists and is not a regular file (require_output_replaceable).
  void stage(const std::string& path, const std::function<void(const std::string& tmp)>& write);
  void stage_text(const std::string& path, const std::string& content);
  /// Renames all staged files into place, in staging order. Throws chiaro::Error (Io).
  void commit();
  bool empty() const { return staged_.empty(); }

 private:
  std::vector<std::pair<std::string, std::string>> staged_;  ///< (destination, temporary)
};

/// Whether `a` and `b` are the same file: for existing paths by identity (device and
/// inode, so "dir/../x", links and hard links count), else by their normalised absolute
/// path (two outputs that do not exist yet).
bool same_file(const std::string& a, const std::string& b);

/// A path and what gave it ("--mask", "-o", "scene texture").
struct NamedPath {
  std::string what, path;
};

/// Throws chiaro::Error naming both if an output is the same file as an input, or two
/// outputs are one file. Empty paths are skipped.
void require_distinct_files(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs);

}  // namespace chiaro
