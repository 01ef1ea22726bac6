// Test helpers: temporary folders, running the built `chiaro`, small hand-made inputs.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "chiaro/core/context.h"
#include "chiaro/core/image.h"

namespace chiaro::test {

/// A shared execution context with `threads` threads (one per count, made on first use and
/// kept for the test binary's life, so tests do not start and stop pools all the time).
ExecutionContext& context(int threads);

/// Threads of this process now (entries of /proc/self/task).
int process_threads();

/// A fresh folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  /// Names of the entries in the folder (sorted).
  std::vector<std::string> entries() const;

 private:
  std::filesystem::path path_;
};

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

/// Runs the built chiaro with `args`, waits, returns exit code and output.
RunResult run_chiaro(const std::vector<std::string>& args);

/// Starts chiaro in the background (output to files in `dir`); returns its pid.
pid_t spawn_chiaro(const std::vector<std::string>& args, const TempDir& dir);
/// Starts chiaro with stdout and stderr to the files `out` and `err`, stdin from
/// /dev/null; `memory_bytes` > 0 caps its address space (not under AddressSanitizer,
/// which needs terabytes of it). Returns its pid.
pid_t spawn_chiaro_to(const std::vector<std::string>& args, const std::string& out, const std::string& err,
                      std::size_t memory_bytes = 0);
/// Waits for a spawned process; returns its exit code (128 + signal if killed).
int wait_exit_code(pid_t pid);

std::string read_file(const std::string& path);
void write_file(const std::string& path, const std::string& content);

/// The folder of real test inputs (../shared/data), or "" if absent.
std::string shared_data();

/// Number of entries in a folder (0 if it does not exist).
int entries_count(const std::string& folder);

/// Number of lines in s.
int line_count(const std::string& s);

/// The message of the chiaro::Error that f() throws; "" if it throws none.
std::string error_of(const std::function<void()>& f);

/// The tests' scene file (its text): [render] of width x height at 1 spp; [sun] along
/// (0.2, 1, 0.1) with the lines `sun`; the "ground" plane (scale 20) and, if `box`, a unit
/// "box" on it; the camera "main" at (2, 3, 4) looking at the origin; then `more` (more
/// cameras or tables).
std::string scene_toml(const std::string& sun = "plane_width = 6", bool box = true, int width = 24, int height = 16,
                       const std::string& more = "");

}  // namespace chiaro::test

/// Skips the test with a clear message when ../shared/data is absent.
#define CHIARO_REQUIRE_SHARED_DATA(var)                                                         \
  const std::string var = ::chiaro::test::shared_data();                                       \
  if (var.empty()) GTEST_SKIP() << "../shared/data not found: real-input test skipped"
