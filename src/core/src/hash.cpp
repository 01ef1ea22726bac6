#include "chiaro/core/hash.h"

#include <cstdio>

#include "chiaro/core/atomic_file.h"

namespace chiaro {

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string content_hash(std::string_view bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a64(bytes)));
  return std::string("fnv1a64:") + buf;
}

std::string file_hash(const std::string& path) { return content_hash(read_text_file(path)); }

}  // namespace chiaro
