// The interpolative material: its colour, its samples on an object and its edits on disk.
#include "chiaro/material/interpolative_material.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "chiaro/core/error.h"
#include "chiaro/material/brightness_file.h"

namespace chiaro {

Rgb texture_rgb(const Image& tex, float u, float v) {
  const float x = (u - std::floor(u)) * float(tex.width) - 0.5f;
  const float y = (1.0f - (v - std::floor(v))) * float(tex.height) - 0.5f;  // v up in UV space
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const float fx = x - fx0, fy = y - fy0;
  auto texel = [&](int i, int j) {
    i = ((i % tex.width) + tex.width) % tex.width;
    j = ((j % tex.height) + tex.height) % tex.height;
    return &tex.pixels[(std::size_t(j) * tex.width + i) * 3];
  };
  const int x0 = int(fx0), y0 = int(fy0);
  const float *a = texel(x0, y0), *b = texel(x0 + 1, y0), *c = texel(x0, y0 + 1), *d = texel(x0 + 1, y0 + 1);
  Rgb out;
  for (int k = 0; k < 3; ++k) {
    // The same operations, in the same order, as the renderer's former Vec3 lookup.
    out[std::size_t(k)] = (a[k] * (1 - fx) + b[k] * fx) * (1 - fy) + (c[k] * (1 - fx) + d[k] * fx) * fy;
  }
  return out;
}

Rgb InterpolativeMaterial::colour(float s, float u, float v) const {
  Rgb c[3];
  for (int t = 0; t < 3; ++t) {
    Rgb k = colours[std::size_t(t)];
    if (!textures[std::size_t(t)].empty()) {
      const Rgb x = texture_rgb(textures[std::size_t(t)], u, v);
      for (int i = 0; i < 3; ++i) k[std::size_t(i)] = k[std::size_t(i)] * x[std::size_t(i)];
    }
    c[t] = k;
  }
  return interpolate_colour(c[kDim], c[kMid], c[kHigh], s);
}

void prepare_interpolative(InterpolativeMaterial& m, const TriangleMesh& object_mesh, const TriangleMesh& placed_mesh) {
  if (object_mesh.triangles != placed_mesh.triangles || object_mesh.vertices.size() != placed_mesh.vertices.size()) {
    throw Error("the placed mesh is not the object's mesh (different counts or triangles)");
  }
  float spacing = m.spacing;
  if (!(spacing > 0)) {
    Vec3 lo{std::numeric_limits<float>::max(), std::numeric_limits<float>::max(), std::numeric_limits<float>::max()};
    Vec3 hi{-lo[0], -lo[1], -lo[2]};
    for (const auto& p : object_mesh.vertices) {
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
      }
    }
    const float dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    spacing = std::sqrt(dx * dx + dy * dy + dz * dz) / 200.0f;
  }
  m.object_fingerprint = mesh_fingerprint(object_mesh);
  if (!m.brightness_path.empty()) {
    load_edits(m, m.brightness_path, object_mesh, placed_mesh);
  } else {
    // The layout from the object-space mesh, the positions from the placed one.
    m.samples = MeshColors::from_resolutions_placed(object_mesh, placed_mesh,
                                                    MeshColors::spacing_resolutions(object_mesh, spacing));
    m.has_edits = false;
  }
  m.spacing = spacing;
}

void load_edits(InterpolativeMaterial& m, const std::string& path, const TriangleMesh& object_mesh,
                const TriangleMesh& placed_mesh) {
  MeshColors loaded = load_brightness(path, object_mesh, placed_mesh);
  m.samples = std::move(loaded);
  m.object_fingerprint = mesh_fingerprint(object_mesh);
  m.has_edits = true;
}

void save_edits(const std::string& path, const InterpolativeMaterial& m) {
  if (!m.has_edits) throw Error("brightness file '" + path + "': the material has no edits to save");
  save_brightness(path, m.samples, m.object_fingerprint, double(m.spacing));
}

void place_samples(InterpolativeMaterial& m, const TriangleMesh& object_mesh, const TriangleMesh& placed_mesh) {
  std::vector<float> values = m.samples.values();
  MeshColors placed = MeshColors::from_resolutions_placed(object_mesh, placed_mesh, m.samples.face_resolutions());
  if (placed.sample_count() != values.size()) {
    throw Error("the samples (" + std::to_string(values.size()) + ") do not fit the object's mesh (" +
                std::to_string(placed.sample_count()) + "): a layout of a version 1 file that welds differently");
  }
  placed.set_values(std::move(values));
  m.samples = std::move(placed);
}

}  // namespace chiaro
