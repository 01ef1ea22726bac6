// chiaro render — the scene: objects, the sun with its light mask, ambient fill, cameras
// and render settings (SPEC.md §4). Read from a TOML scene file (docs/scene.md) or built in.
//
// Conventions: right-handed world, y up (the horizon is the xz plane). Lengths are world
// units; angles are degrees. Colours written "#rrggbb" are sRGB and decoded to linear;
// colours written [r, g, b] are linear already. Every object is stored in world space
// (its transform applied at load).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "chiaro/core/image.h"
#include "chiaro/core/mesh.h"
#include "chiaro/material/mesh_colors.h"
#include "chiaro/material/shading_curve.h"
#include "chiaro/render/vec.h"

namespace chiaro::render {

/// The interpolative material (SPEC.md §5): brightness s on the surface picks the colour
/// between three textures, c = 2(c_d(0.5 - s) + c_a s) below 0.5, 2(c_a(1 - s) + c_h(s - 0.5))
/// above, with no lighting. Colours and textures stay as the artist wrote them (sRGB
/// values), so the output shows exactly what the textures hold at s = 0, 0.5 and 1.
struct InterpolativeMaterial {
  enum Tone { kDim = 0, kMid = 1, kHigh = 2 };
  std::array<V3, 3> colours{V3{0.1f, 0.1f, 0.2f}, V3{0.5f, 0.5f, 0.5f}, V3{1.0f, 1.0f, 0.9f}};  ///< sRGB values
  std::array<std::string, 3> texture_paths;  ///< "" = the colour alone
  std::array<Image, 3> textures;             ///< RGB as stored (multiplies the colour)
  ShadingCurve curve = ShadingCurve::smooth();
  float spacing = 0;            ///< world-space sample spacing bound of the mesh colors
  std::string brightness_path;  ///< edited brightness file ("" = none: edits start at f_s)
  MeshColors samples;           ///< the edited brightness s (the values of the samples)
  MeshColors defaults;          ///< the same samples holding f_s (Renderer::initialise_brightness)
  bool edited_loaded = false;   ///< samples hold a loaded file (not just the defaults)
  bool initialised = false;     ///< defaults are computed

  /// The colour for brightness s at UV (u, v) (sRGB values).
  V3 colour(float s, float u, float v) const;
};

struct Material {
  V3 albedo{0.8f, 0.8f, 0.8f};  ///< linear reflectance in [0, 1]
  std::string texture_path;      ///< albedo texture through the mesh's UVs ("" = none)
  Image texture;                 ///< linear RGB (sRGB-decoded unless the file is EXR)
  /// Set for `type = "interpolative"`: the object shows brightness, not light energy.
  std::shared_ptr<InterpolativeMaterial> interpolative;
};

struct SceneObject {
  std::string name;
  std::string source;  ///< mesh path or "primitive:<name>"
  TriangleMesh mesh;   ///< world space; normals always filled (unit)
  Material material;
};

/// The controls production gobo filters offer, applied to the light mask.
struct GoboControls {
  enum class Wrap { Clamp, Black, Repeat, Mirror };
  float density = 1.0f;   ///< 0 = no effect (white), 1 = the mask as it is
  bool invert = false;    ///< use 1 - mask
  Wrap wrap = Wrap::Clamp;  ///< outside the mask plane
  float offset_u = 0.0f, offset_v = 0.0f;  ///< moves the mask, in plane widths/heights (u right, v down)
  float rotation = 0.0f;  ///< degrees, counter-clockwise as seen from the sun
  float scale = 1.0f;     ///< > 1 enlarges the mask on the plane
  V3 tint{1, 1, 1};       ///< multiplies the light passing through
};

struct Sun {
  V3 direction{0, 1, 0};   ///< unit vector from the scene towards the sun
  V3 colour{1, 1, 1};      ///< linear
  float intensity = 3.14159265f;  ///< irradiance on a surface facing the sun (white: radiance 1 at pi)
  // The defaults describe the same sun and mask plane as [soften]'s (SoftenParams): a mask
  // softened with the defaults fits a scene with the defaults.
  float angular_diameter = 0.53f;  ///< degrees (the real sun); soft shadows when samples per pixel > 1
  std::string mask;        ///< light mask file or '####' sequence ("" = none); resolved path
  V3 centre{0, 0, 0};      ///< a point of the mask plane (the centre of the light view)
  float plane_width = 8.0f;    ///< the mask plane's width, world units (as [soften] plane_width)
  float plane_height = 0.0f;   ///< 0: from the mask's aspect (square without a mask)
  V3 up{0, 0, -1};         ///< the mask's up direction (projected onto the plane)
  GoboControls gobo;
};

/// Fill light: radiance albedo * mix(ground, sky, (1 + n.y) / 2); a constant when equal.
struct Ambient {
  V3 sky{0.05f, 0.05f, 0.05f};
  V3 ground{0.05f, 0.05f, 0.05f};
};

struct Camera {
  std::string name;
  bool orthographic = false;
  V3 position{0, 1, 5};
  V3 forward{0, 0, -1};  ///< unit; from look_at (perspective) or direction (orthographic)
  V3 up{0, 1, 0};
  float fov = 40.0f;     ///< vertical field of view, degrees (perspective)
  float width = 4.0f;    ///< view width, world units (orthographic)
};

struct RenderSettings {
  int width = 960, height = 540;
  int spp = 4;                ///< samples per pixel
  std::uint64_t seed = 1;
  V3 background{0, 0, 0};     ///< linear, where no object is hit
  std::string camera;         ///< default camera ("" = the first)
};

/// A further light for the interpolative material's default brightness (`[[light]]`):
/// s = f_s(sum of visibility * max(0, n.l) * intensity over the sun and these lights).
/// Lambert objects are lit by the sun and the ambient fill only.
struct BrightnessLight {
  bool point = false;
  V3 direction{0, 1, 0};  ///< directional: unit, from the scene towards the light
  V3 position{};          ///< point light
  float intensity = 1.0f;
  bool inverse_square = true;  ///< point light: intensity / d^2
};

struct Scene {
  std::string path;  ///< the scene file, or "built-in"
  std::vector<SceneObject> objects;
  Sun sun;
  Ambient ambient;
  std::vector<BrightnessLight> lights;
  std::vector<Camera> cameras;
  RenderSettings render;

  /// The named camera ("" = the render settings' default). Throws listing the cameras.
  const Camera& camera(const std::string& name) const;
};

/// Reads and validates a scene file; meshes and textures are loaded. Every error names
/// the file, the line and the key ("scene.toml:12: sun.direction: ...").
Scene load_scene(const std::string& path);

/// The built-in demo scene: a ground plane and a statue-like figure on a pedestal, one
/// camera "main", a sun from the upper left; no mask.
Scene builtin_scene();

/// Procedural meshes, unit-sized and centred: "plane" (1 x 1 in xz, normal +y), "box"
/// (1 x 1 x 1), "sphere" (diameter 1) and "statue" (the demo figure, base at y = 0, about
/// 2.2 tall). Throws for another name.
TriangleMesh primitive_mesh(const std::string& name);

/// Fills per-vertex normals (area-weighted) for a mesh that has none.
void ensure_normals(TriangleMesh& mesh);

/// Bilinear, repeating lookup of an RGB image at UV (u, v) (v up).
V3 sample_texture(const Image& texture, float u, float v);

/// Sets up an interpolative material on `mesh`: builds its mesh colors at `spacing` (0 =
/// the mesh's bounding-box diagonal / 200) and loads `brightness_path` if set. Throws
/// naming `what` (e.g. "scene.toml:9: object[1].material").
void prepare_interpolative(InterpolativeMaterial& m, const TriangleMesh& mesh, const std::string& what);

}  // namespace chiaro::render
