// chiaro — atomic file output.
//
// Every file chiaro writes goes through here: the content is written to a temporary file
// in the destination's folder, then renamed over the destination. A failure (or an
// exception from the writer) removes the temporary file, so no partial output remains.
#pragma once

#include <functional>
#include <string>

namespace chiaro {

/// A temporary path next to `path`, keeping its extension (so format detection by
/// extension still works): "dir/.name.tmp-<pid>-<n>.ext".
std::string temporary_path_for(const std::string& path);

/// Calls `write(tmp)` and renames tmp to `path`. Throws chiaro::Error (Io) naming `path`
/// if the rename fails; removes tmp on any failure and rethrows.
void write_atomically(const std::string& path, const std::function<void(const std::string& tmp)>& write);

/// Writes `content` to `path` atomically.
void write_text_file(const std::string& path, const std::string& content);

/// Reads a whole file; throws chiaro::Error naming `path` if it cannot be read.
std::string read_text_file(const std::string& path);

/// Throws chiaro::Error naming `path` if a file could not be created there (its folder is
/// missing or not writable, or the path is a folder). Call before long work.
void require_writable(const std::string& path);

}  // namespace chiaro
