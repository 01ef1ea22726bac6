// chiaro — content fingerprints (FNV-1a, 64 bit) for recording which inputs made a result.
// Not cryptographic: it tells a changed file from an unchanged one.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace chiaro {

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h = 0xcbf29ce484222325ULL);

/// "fnv1a64:<16 hex digits>" of the bytes.
std::string content_hash(std::string_view bytes);

/// content_hash of a file's bytes; throws chiaro::Error naming the path.
std::string file_hash(const std::string& path);

}  // namespace chiaro
