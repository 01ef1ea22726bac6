// chiaro pattern — elemental shapes and their instances.
//
// Shape space: an ElementalShape is a triangle mesh normalised so that its bounding box
// is centred on the origin and its longest side in x/y is 1. The light looks along -z;
// +y is "up" on the plane (towards the top of the image). With orient = "auto" the
// mesh is first rotated so its flattest principal axis is z (a leaf faces the light) and
// its longest is y (it points up).
//
// Plane space: an instance's centre (x, y) is in normalised plane coordinates, x in
// [0,1] across the width, y in [0,1] down the height (image convention). Its size in
// pixels is scale * shape_size * image width, so a pattern renders the same at any size
// of the same aspect ratio.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "chiaro/core/mesh.h"

namespace chiaro {

struct ElementalShape {
  std::string source;  ///< "builtin:leaf" or the mesh file's path
  std::string hash;    ///< content hash of the source file ("" for built-ins)
  std::vector<Vec3> vertices;                          ///< normalised, see above
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< indices into vertices
};

/// Normalises a mesh into shape space; `orient_auto` as described above. Throws
/// chiaro::Error (naming `source`) if the mesh has no extent in the plane.
ElementalShape make_shape(const TriangleMesh& mesh, std::string source, bool orient_auto);

/// Loads a mesh file (any Assimp format) and normalises it.
ElementalShape load_shape(const std::string& path, bool orient_auto);

/// The built-in leaf: curved, pointed, with a slight sideways bend; 36 triangles.
TriangleMesh builtin_leaf_mesh();
ElementalShape builtin_leaf();
inline constexpr const char* kBuiltinLeaf = "builtin:leaf";

/// Resolves a shape source: "builtin:leaf" or a mesh path.
ElementalShape shape_from_source(const std::string& source, bool orient_auto);

/// One instance of an elemental shape on the mask plane.
struct ShapeInstance {
  std::uint32_t shape = 0;  ///< index into the pattern's shapes
  double x = 0.5, y = 0.5;  ///< centre, normalised plane coordinates
  double rot_x = 0.0;       ///< tilt about the plane's x axis, degrees
  double rot_y = 0.0;       ///< tilt about the plane's y axis, degrees
  double rot_z = 0.0;       ///< in-plane rotation, degrees (counter-clockwise as seen from the light)
  double scale = 1.0;       ///< size relative to shape_size
  int layer = -1;           ///< soften layer (0 = the first [[soften.layer]]); -1 = not assigned
  int colour = -1;          ///< palette index in colour mode; -1 = not assigned
  bool locked = false;      ///< the optimiser never deletes, grows, shrinks or perturbs it (PATTERN.json "locked")

  bool operator==(const ShapeInstance&) const = default;
};

}  // namespace chiaro
