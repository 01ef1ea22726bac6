// Hand-made shapes and guides for the pattern tests.
#pragma once

#include <gtest/gtest.h>

#include <vector>

#include "chiaro/core/image.h"
#include "chiaro/pattern/optimizer.h"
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

/// One result across a loop over thread counts: the first run's instances and z are kept,
/// and every later run must give the same ones (the same bytes whatever the thread count).
struct SameForEveryThreadCount {
  std::vector<ShapeInstance> instances;
  double z = -1;
  bool seen = false;
  void check(const PatternOptimizer& opt) {
    if (!seen) {
      instances = opt.instances();
      z = opt.z();
      seen = true;
      return;
    }
    EXPECT_EQ(opt.instances(), instances);
    EXPECT_EQ(opt.z(), z);
  }
};

}  // namespace chiaro::test
