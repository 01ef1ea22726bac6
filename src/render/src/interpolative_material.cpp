// The interpolative material's colour and its set-up on a mesh.
#include <algorithm>
#include <cmath>
#include <limits>

#include "chiaro/core/error.h"
#include "chiaro/material/brightness_file.h"
#include "chiaro/material/interpolative.h"
#include "chiaro/render/scene.h"

namespace chiaro::render {

V3 sample_texture(const Image& tex, float u, float v) {
  const float x = (u - std::floor(u)) * float(tex.width) - 0.5f;
  const float y = (1.0f - (v - std::floor(v))) * float(tex.height) - 0.5f;  // v up in UV space
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const float fx = x - fx0, fy = y - fy0;
  auto texel = [&](int i, int j) {
    i = ((i % tex.width) + tex.width) % tex.width;
    j = ((j % tex.height) + tex.height) % tex.height;
    const float* p = &tex.pixels[(std::size_t(j) * tex.width + i) * 3];
    return V3{p[0], p[1], p[2]};
  };
  const int x0 = int(fx0), y0 = int(fy0);
  return (texel(x0, y0) * (1 - fx) + texel(x0 + 1, y0) * fx) * (1 - fy) +
         (texel(x0, y0 + 1) * (1 - fx) + texel(x0 + 1, y0 + 1) * fx) * fy;
}

V3 InterpolativeMaterial::colour(float s, float u, float v) const {
  Rgb c[3];
  for (int t = 0; t < 3; ++t) {
    V3 k = colours[t];
    if (!textures[t].empty()) k = k * sample_texture(textures[t], u, v);
    c[t] = {k.x, k.y, k.z};
  }
  const Rgb out = interpolate_colour(c[kDim], c[kMid], c[kHigh], s);
  return {out[0], out[1], out[2]};
}

void prepare_interpolative(InterpolativeMaterial& m, const TriangleMesh& mesh, const std::string& what) {
  float spacing = m.spacing;
  if (!(spacing > 0)) {
    Vec3f lo{std::numeric_limits<float>::max(), std::numeric_limits<float>::max(), std::numeric_limits<float>::max()};
    Vec3f hi{-lo[0], -lo[1], -lo[2]};
    for (const auto& p : mesh.vertices) {
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
      }
    }
    const float dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    spacing = std::sqrt(dx * dx + dy * dy + dz * dz) / 200.0f;
    m.spacing = spacing;
  }
  try {
    if (!m.brightness_path.empty()) {
      m.samples = load_brightness(m.brightness_path, mesh);
      m.edited_loaded = true;
    } else {
      m.samples = MeshColors::from_spacing(mesh, spacing);
      m.edited_loaded = false;
    }
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
}

}  // namespace chiaro::render
