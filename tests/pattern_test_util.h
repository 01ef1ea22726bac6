// Hand-made shapes and guides for the pattern tests.
#pragma once

#include "chiaro/core/image.h"
#include "chiaro/pattern/shape.h"

namespace chiaro::test {

/// A flat unit square (two triangles) in shape space: side 1 at scale 1.
inline ElementalShape square_shape() {
  TriangleMesh m;
  m.vertices = {{-0.5f, -0.5f, 0.f}, {0.5f, -0.5f, 0.f}, {0.5f, 0.5f, 0.f}, {-0.5f, 0.5f, 0.f}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return make_shape(m, "test:square", false);
}

inline Image flat_guide(int w, int h, float v) { return Image(w, h, 1, v); }

}  // namespace chiaro::test
