// chiaro — the interpolative material (docs/algorithms.md §5): three tone colours/textures, the shading
// curve f_s and the edited brightness s on the mesh's samples (Mesh Colors).
//
// Ownership: a plain value. A scene object holds its material (render/scene.h); copying
// the object copies the material, edits included. Nothing else holds a pointer into it:
// the renderer reads it through the scene it borrows (render/renderer.h) and keeps the
// default brightness f_s — which depends on the sun, the lights and the mask, not on the
// material alone — in its own cache. Painting changes `samples` through a non-const
// reference (render/paint.h).
//
// Spaces: the sample layout (per-face resolutions) follows from the *object-space* mesh
// and an object-space spacing, and a brightness file names the object-space mesh
// (brightness_file.h), so moving, rotating or uniformly scaling the object keeps the
// layout and the edits. The sample positions and normals are those of the *placed*
// (world-space) mesh, where lights, masks and brushes live.
//
// Thread safety: const members are safe from any number of threads; mutation needs the
// caller's exclusion (as for any value).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "chiaro/core/image.h"
#include "chiaro/core/mesh.h"
#include "chiaro/material/interpolative.h"
#include "chiaro/material/mesh_colors.h"
#include "chiaro/material/shading_curve.h"

namespace chiaro {

struct InterpolativeMaterial {
  enum Tone { kDim = 0, kMid = 1, kHigh = 2 };
  /// c = 2(c_d(0.5 - s) + c_a s) below 0.5, 2(c_a(1 - s) + c_h(s - 0.5)) above, no
  /// lighting. Colours and textures stay as the artist wrote them (sRGB values).
  std::array<Rgb, 3> colours{Rgb{0.1f, 0.1f, 0.2f}, Rgb{0.5f, 0.5f, 0.5f}, Rgb{1.0f, 1.0f, 0.9f}};
  std::array<std::string, 3> texture_paths;  ///< "" = the colour alone
  std::array<Image, 3> textures;             ///< RGB as stored (multiplies the colour)
  ShadingCurve curve = ShadingCurve::smooth();
  /// Object-space bound of the sample spacing (0 before prepare_interpolative: the
  /// object-space bounding-box diagonal / 200; prepare stores the value used).
  float spacing = 0;
  std::string brightness_path;  ///< edited brightness file ("" = none)
  /// The samples on the placed mesh. Their values are the edits when has_edits; otherwise
  /// they are unused (0) and the edited view shows the default brightness f_s.
  MeshColors samples;
  MeshFingerprint object_fingerprint;  ///< of the object-space mesh (what a .cbrt names)
  bool has_edits = false;              ///< samples hold a loaded file or painted values

  /// The colour for brightness s at UV (u, v) (sRGB values).
  Rgb colour(float s, float u, float v) const;
};

/// Bilinear, repeating lookup of an RGB image at UV (u, v) (v up).
Rgb texture_rgb(const Image& texture, float u, float v);

/// Sets up `m` on an object: its layout from `object_mesh` (object space) at m.spacing (0:
/// the object-space bounding-box diagonal / 200, stored back), the samples placed on
/// `placed_mesh` (the same mesh in world space: same counts and triangles), and the file
/// m.brightness_path loaded if set (load_edits). Throws chiaro::Error.
void prepare_interpolative(InterpolativeMaterial& m, const TriangleMesh& object_mesh, const TriangleMesh& placed_mesh);

/// Replaces the edits by the file `path` (version 2: painted on `object_mesh`; version 1:
/// on `placed_mesh`, the world-space mesh old files fingerprinted). Throws chiaro::Error
/// naming the file; `m` is unchanged then.
void load_edits(InterpolativeMaterial& m, const std::string& path, const TriangleMesh& object_mesh,
                const TriangleMesh& placed_mesh);

/// Writes the edits as a version 2 .cbrt (tied to the object-space mesh). Throws
/// chiaro::Error when there are none (has_edits false) or the write fails.
void save_edits(const std::string& path, const InterpolativeMaterial& m);

/// Keeps the layout and the values, moves the samples onto `placed_mesh` (the object's
/// `object_mesh` placed anew). Throws chiaro::Error if the meshes do not match the layout.
void place_samples(InterpolativeMaterial& m, const TriangleMesh& object_mesh, const TriangleMesh& placed_mesh);

}  // namespace chiaro
