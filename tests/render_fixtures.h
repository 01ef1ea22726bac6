// Hand-made scenes for the renderer's tests: primitives placed by scale and translation, and
// a ground under a sun seen by an orthographic camera from straight above, its mask plane;
// the top camera of the tests' scene files.
#pragma once

#include <sstream>
#include <string>

#include "chiaro/core/math.h"
#include "chiaro/render/light_mask.h"
#include "chiaro/render/scene.h"

namespace chiaro::test {

/// Primitive `primitive` ("plane", "box", ...) scaled, then translated, Lambert `albedo`.
inline render::SceneObject primitive_object(const std::string& primitive, Vec3 scale, Vec3 translate,
                                            Vec3 albedo = {0.5f, 0.5f, 0.5f}) {
  render::SceneObject o;
  o.name = primitive + std::to_string(int(translate.x * 100)) + "_" + std::to_string(int(translate.y * 100));
  o.source = "primitive:" + primitive;
  o.mesh = render::primitive_mesh(primitive);
  for (auto& v : o.mesh.vertices) {
    v = {v[0] * scale.x + translate.x, v[1] * scale.y + translate.y, v[2] * scale.z + translate.z};
  }
  o.material.albedo = albedo;
  return o;
}

/// `ground` under a sun from `sun_direction` (intensity pi, white, a point: no disk), no
/// ambient; the mask plane 4 wide centred at the origin, its image x along world +x and its
/// image y (down) along world +z; an orthographic camera "top" looking straight down,
/// `view_width` wide (image x = world x, image y = world z).
inline render::Scene overhead_scene(render::SceneObject ground, Vec3 sun_direction, float view_width) {
  render::Scene s;
  s.path = "test";
  s.objects.push_back(std::move(ground));
  s.sun.direction = sun_direction;
  s.sun.intensity = kPiF;
  s.sun.colour = {1, 1, 1};
  s.sun.angular_diameter = 0.0f;
  s.sun.centre = {0, 0, 0};
  s.sun.plane_width = 4;
  s.sun.up = {0, 0, -1};
  s.ambient.sky = s.ambient.ground = {0, 0, 0};
  render::Camera top;
  top.name = "top";
  top.orthographic = true;
  top.position = {0, 10, 0};
  top.forward = {0, -1, 0};
  top.up = {0, 0, -1};
  top.width = view_width;
  s.cameras.push_back(top);
  return s;
}

/// A scene file's [[camera]] "top" (its text): orthographic, looking down -y from y = `height`,
/// `width` wide, image up along -z (as tests/python/conftest.py's top_camera).
inline std::string top_camera_toml(double width, double height = 5) {
  std::ostringstream t;
  t << "\n[[camera]]\nname = \"top\"\ntype = \"orthographic\"\nposition = [0, " << height
    << ", 0]\ndirection = [0, -1, 0]\nup = [0, 0, -1]\nwidth = " << width << "\n";
  return t.str();
}

/// A mask plane `width` x `height` centred at the origin, seen from straight above (forward
/// -y): image x along world +x, image y (down) along world +z (up = -z), as overhead_scene's.
inline render::MaskFrame overhead_frame(float width, float height) {
  render::MaskFrame f;
  f.centre = {0, 0, 0};
  f.right = {1, 0, 0};
  f.up = {0, 0, -1};
  f.forward = {0, -1, 0};
  f.width = width;
  f.height = height;
  return f;
}

}  // namespace chiaro::test
