// chiaro — triangle meshes read through Assimp (FBX, OBJ, glTF, PLY, and all Assimp reads).
//
// All meshes of a file are merged into one, each with its node's transform applied, and
// polygons are triangulated; points and lines are dropped. Units and axes are the file's.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace chiaro {

using Vec3f = std::array<float, 3>;

struct TriangleMesh {
  std::vector<Vec3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  /// Total surface area (world units squared).
  double area() const;
};

/// Throws chiaro::Error naming the path if the file is missing, cannot be parsed, has no
/// triangles or has zero surface area.
TriangleMesh load_mesh(const std::string& path);

}  // namespace chiaro
