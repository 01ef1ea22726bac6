// chiaro fuzzing — shared plumbing for the libFuzzer targets (tests/fuzz/README.md).
//
// Every target feeds one input to one of chiaro's readers, exactly as the CLI would
// (through a file when the reader takes a path). A reader may refuse the input with
// chiaro::Error — that is the promised behaviour; anything else that escapes (another
// exception, a crash, a sanitizer report, a hang, unbounded memory) is a defect.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

namespace chiaro::fuzz {

/// A folder of this process's own for the files a target writes (under TMPDIR).
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    auto d = std::filesystem::path(tmp && *tmp ? tmp : "/tmp") / ("chiaro-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes `bytes` to scratch_dir()/name and returns its path.
inline std::string write_input(std::string_view name, const std::uint8_t* data, std::size_t size) {
  const std::string path = (scratch_dir() / std::string(name)).string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();  // the harness itself failed, not chiaro
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace chiaro::fuzz
