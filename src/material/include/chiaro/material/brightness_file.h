// chiaro — the edited brightness of one mesh on disk (".cbrt", binary, version 1).
//
// Byte layout (all little-endian; F = triangles, N = samples):
//   offset  size  field
//        0     8  magic "CHIBRT\r\n" (43 48 49 42 52 54 0d 0a)
//        8     4  uint32 version = 1
//       12     4  uint32 sample encoding = 1 (float32; the only one in version 1)
//       16     8  uint64 mesh vertex count      (16..39: the MeshFingerprint of the
//       24     8  uint64 mesh triangle count     painted mesh, see mesh_colors.h)
//       32     8  uint64 mesh hash (FNV-1a 64)
//       40     8  uint64 N
//       48   4F   uint32 resolution R_f per face (powers of two)
//   48+4F    4N   float32 s per sample, MeshColors sample order, each in [0,1]
//   48+4F+4N  8   uint64 checksum: FNV-1a 64 of all preceding bytes
// Total size 56 + 4F + 4N. The sample layout follows from the mesh and the resolutions
// (see mesh_colors.h), so loading rebuilds it; textures are not in the file and can be
// swapped freely. float32 keeps the edits bit-exact (uint16 would round every save).
//
// Errors (chiaro::Error, message naming the path): missing/unreadable file; bad magic;
// unsupported version or encoding; truncated or over-long file; checksum mismatch
// (corrupted); a mesh that is not the one painted (counts or hash differ); resolutions or
// a sample count that do not fit the mesh; values outside [0,1]. Saving is atomic.
#pragma once

#include <string>

#include "chiaro/core/mesh.h"
#include "chiaro/material/mesh_colors.h"

namespace chiaro {

inline constexpr const char* kBrightnessExtension = ".cbrt";

/// Writes `samples` (its resolutions, values and the fingerprint of the mesh it was built
/// from) atomically to `path`. Throws chiaro::Error (Io) naming the path on failure.
void save_brightness(const std::string& path, const MeshColors& samples);

/// Reads `path` and rebuilds the samples on `mesh`, which must be the mesh it was painted
/// on. Throws chiaro::Error naming the path and what is wrong (file comment).
MeshColors load_brightness(const std::string& path, const TriangleMesh& mesh, const MeshColorsOptions& options = {});

}  // namespace chiaro
