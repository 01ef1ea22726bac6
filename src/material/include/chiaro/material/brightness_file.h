// chiaro — the edited brightness of one mesh on disk (".cbrt", binary; version 2 written,
// versions 1 and 2 read).
//
// Byte layout of version 2 (all little-endian; F = triangles, N = samples):
//   offset  size  field
//        0     8  magic "CHIBRT\r\n" (43 48 49 42 52 54 0d 0a)
//        8     4  uint32 version = 2
//       12     4  uint32 sample encoding = 1 (float32; the only one)
//       16     8  uint64 mesh vertex count      (16..39: the MeshFingerprint of the
//       24     8  uint64 mesh triangle count     painted mesh in its own, object space:
//       32     8  uint64 mesh hash (FNV-1a 64)   as read, before the scene places it)
//       40     8  uint64 N
//       48     8  float64 object-space sample spacing the layout was built for (0 = not
//                 recorded; informational: the resolutions below define the layout)
//       56   4F   uint32 resolution R_f per face (powers of two)
//   56+4F    4N   float32 s per sample, MeshColors sample order, each in [0,1]
//   56+4F+4N  8   uint64 checksum: FNV-1a 64 of all preceding bytes
// Total size 64 + 4F + 4N. Version 1 is the same without the spacing field (resolutions
// at 48, total 56 + 4F + 4N), and its fingerprint is that of the mesh as placed in the
// scene (world space, the object's transform applied), so a version 1 file only loads on
// the object where it was painted, placed as it was. A version 2 file loads on any
// placement of the same object-space mesh: moving, rotating or scaling the object keeps
// the edits. The sample layout follows from the mesh and the resolutions (mesh_colors.h),
// so loading rebuilds it; textures are not in the file and can be swapped freely. float32
// keeps the edits bit-exact (uint16 would round every save).
//
// Errors (chiaro::Error, message naming the path): missing/unreadable file; bad magic;
// unsupported version or encoding; truncated or over-long file; checksum mismatch
// (corrupted); a mesh that is not the one painted (counts or hash differ); resolutions or
// a sample count that do not fit the mesh; values outside [0,1]; a bad spacing field.
// Saving is atomic.
#pragma once

#include <cstdint>
#include <string>

#include "chiaro/core/mesh.h"
#include "chiaro/material/mesh_colors.h"

namespace chiaro {

inline constexpr const char* kBrightnessExtension = ".cbrt";

inline constexpr std::uint32_t kBrightnessFileVersion = 2;  ///< the version written

/// Writes `samples` (resolutions and values) as version 2 atomically to `path`, naming
/// `object_mesh` (the fingerprint of the painted mesh in object space) and the
/// object-space `spacing` (0 = not recorded). Throws chiaro::Error (Io) naming the path.
void save_brightness(const std::string& path, const MeshColors& samples, const MeshFingerprint& object_mesh,
                     double spacing = 0.0);
/// The same for samples built on a mesh in its own space (object space = placed):
/// names samples.fingerprint().
void save_brightness(const std::string& path, const MeshColors& samples);

/// Reads `path` and rebuilds the samples on `placed_mesh`. A version 2 file must name
/// `object_mesh` (the same mesh in object space), a version 1 file `placed_mesh`. The two
/// meshes must have the same counts and triangles. Throws chiaro::Error naming the path
/// and what is wrong (file comment).
MeshColors load_brightness(const std::string& path, const TriangleMesh& object_mesh, const TriangleMesh& placed_mesh,
                           const MeshColorsOptions& options = {});
/// The same for a mesh in its own space (object space = placed).
MeshColors load_brightness(const std::string& path, const TriangleMesh& mesh, const MeshColorsOptions& options = {});

}  // namespace chiaro
