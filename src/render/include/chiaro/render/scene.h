// chiaro render — the scene: objects, the sun with its light mask, ambient fill, cameras
// and render settings (docs/algorithms.md §4). Read from a TOML scene file (docs/scene.md) or built in.
//
// Conventions: right-handed world, y up (the horizon is the xz plane). Lengths are world
// units; angles are degrees. Colours written "#rrggbb" are sRGB and decoded to linear;
// colours written [r, g, b] are linear already. Every object keeps its mesh as read (object
// space, shared between objects of the same file) and placed in world space (its
// transform applied at load); the renderer traces the placed mesh.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "chiaro/core/image.h"
#include "chiaro/core/mesh.h"
#include "chiaro/core/parameters.h"
#include "chiaro/core/sun.h"
#include "chiaro/core/toml_fwd.h"
#include "chiaro/material/interpolative_material.h"
#include "chiaro/material/mesh_colors.h"
#include "chiaro/material/shading_curve.h"
#include "chiaro/render/transform.h"

namespace chiaro::render {

/// The interpolative material lives in the material library (a plain value: colours,
/// textures, curve, the edited brightness on the object's samples).
using chiaro::InterpolativeMaterial;

struct Material {
  Vec3 albedo{0.8f, 0.8f, 0.8f};  ///< linear reflectance in [0, 1]
  std::string texture_path;      ///< albedo texture through the mesh's UVs ("" = none)
  Image texture;                 ///< linear RGB (sRGB-decoded unless the file is EXR)
  /// Set for `type = "interpolative"`: the object shows brightness, not light energy.
  /// Owned by value: copying the object copies its material and edits.
  std::optional<InterpolativeMaterial> interpolative;
};

/// Where an object's own (object-space) mesh goes in the world: scale, then rotate about
/// X, then Y, then Z (degrees), then translate (make_transform).
struct Placement {
  Vec3 translate{};
  Vec3 rotate{};
  Vec3 scale{1, 1, 1};
};

struct SceneObject {
  std::string name;
  std::string source;  ///< mesh path or "primitive:<name>"
  /// The mesh as read, in object space (normals filled), shared by the objects of a scene
  /// that place the same file (each file is read once). Null: `mesh` is its own object
  /// space (built-in objects, meshes built by a host).
  std::shared_ptr<const TriangleMesh> object_mesh;
  Placement placement;  ///< object_mesh -> mesh
  TriangleMesh mesh;    ///< world space, placed (what the renderer traces); normals always filled (unit)
  Material material;

  /// The object-space mesh: *object_mesh, else mesh.
  const TriangleMesh& own_mesh() const { return object_mesh ? *object_mesh : mesh; }
};

/// Places obj.object_mesh by obj.placement into obj.mesh (vertices by the transform,
/// normals by its inverse transpose) and moves an interpolative material's samples along,
/// keeping their layout and edits. No-op without object_mesh. A host that moves an object
/// calls it, then builds a new Renderer (the BVH holds the old positions).
void place_object(SceneObject& obj);

/// The controls production gobo filters offer, applied to the light mask.
struct GoboControls {
  enum class Wrap { Clamp, Black, Repeat, Mirror };
  /// How a point between texels reads the mask: bilinear in the four nearest texels, or
  /// the one texel it falls in (LightMask::footprint_uv).
  enum class Filter { Bilinear, Nearest };
  float density = 1.0f;   ///< 0 = no effect (white), 1 = the mask as it is
  bool invert = false;    ///< use 1 - mask
  Wrap wrap = Wrap::Clamp;  ///< outside the mask plane
  Filter filter = Filter::Bilinear;  ///< `[sun] filter`
  float offset_u = 0.0f, offset_v = 0.0f;  ///< moves the mask, in plane widths/heights (u right, v down)
  float rotation = 0.0f;  ///< degrees, counter-clockwise as seen from the sun
  float scale = 1.0f;     ///< > 1 enlarges the mask on the plane
  Vec3 tint{1, 1, 1};       ///< multiplies the light passing through
};

struct Sun {
  Vec3 direction{0, 1, 0};   ///< unit vector from the scene towards the sun
  Vec3 colour{1, 1, 1};      ///< linear
  float intensity = 3.14159265f;  ///< irradiance on a surface facing the sun (white: radiance 1 at pi)
  // The defaults describe the same sun and mask plane as [soften]'s (SoftenParams): a mask
  // softened with the defaults fits a scene with the defaults.
  float angular_diameter = float(kSunAngularDiameter);  ///< degrees [0, kSunAngularDiameterMax] (core/sun.h); soft shadows when samples per pixel > 1
  std::string mask;        ///< light mask file or '####' sequence ("" = none); resolved path
  Vec3 centre{0, 0, 0};      ///< a point of the mask plane (the centre of the light view)
  float plane_width = 8.0f;    ///< the mask plane's width, world units (as [soften] plane_width)
  float plane_height = 0.0f;   ///< 0: from the mask's aspect (square without a mask)
  Vec3 up{0, 0, -1};         ///< the mask's up direction (projected onto the plane)
  GoboControls gobo;
  /// Whether the scene gives the mask plane: both plane_width and centre were read (or the
  /// built-in scene's); `chiaro shot` otherwise frames the plane on what the camera sees.
  bool plane_given = false;
};

/// Fill light: radiance albedo * mix(ground, sky, (1 + n.y) / 2); a constant when equal.
struct Ambient {
  Vec3 sky{0.05f, 0.05f, 0.05f};
  Vec3 ground{0.05f, 0.05f, 0.05f};
};

struct Camera {
  std::string name;
  bool orthographic = false;
  Vec3 position{0, 1, 5};
  Vec3 forward{0, 0, -1};  ///< unit; from look_at (perspective) or direction (orthographic)
  Vec3 up{0, 1, 0};
  float fov = 40.0f;     ///< vertical field of view, degrees (perspective)
  float width = 4.0f;    ///< view width, world units (orthographic)
};

struct RenderSettings {
  int width = 960, height = 540;
  int spp = 4;                ///< samples per pixel
  std::uint64_t seed = 1;
  Vec3 background{0, 0, 0};     ///< linear, where no object is hit
  std::string camera;         ///< default camera ("" = the first)
};

/// A further light for the interpolative material's default brightness (`[[light]]`):
/// s = f_s(sum of visibility * max(0, n.l) * intensity over the sun and these lights).
/// Lambert objects are lit by the sun and the ambient fill only.
struct BrightnessLight {
  bool point = false;
  Vec3 direction{0, 1, 0};  ///< directional: unit, from the scene towards the light
  Vec3 position{};          ///< point light
  float intensity = 1.0f;
  bool inverse_square = true;  ///< point light: intensity / d^2
};

/// One file a scene file names: a path-valued key (scene_file_refs).
struct SceneFileRef {
  std::string key;   ///< its TOML path, as messages name it: "sun.mask", "object[1].material.dim_texture"
  std::string path;  ///< the value: as written (scene_file_refs), resolved against the scene's folder (Scene::files)
  int object = -1;   ///< the [[object]] it belongs to (index into the array); -1: none (sun.mask)
  std::string what;  ///< what the file is: "mesh", "texture", "brightness" or "mask"
};

/// The path-valued keys of a scene file, the one list of them: each [[object]]'s mesh, its
/// material's texture, dim_texture, mid_texture, high_texture and brightness (in that order,
/// object by object), then sun.mask. Only the keys present with a string value (their types
/// and the rest are load_scene's to check). Paths are relative to the scene file's folder
/// unless absolute; `chiaro render`'s inputs and the studio's rebasing of a copied scene use it.
std::vector<SceneFileRef> scene_file_refs(const toml::table& root);

/// `root` with every relative path it names (scene_file_refs) rebased from the folder `from`
/// onto the folder `to`, so that a copy of the scene file written into `to` names the same
/// files (relative where it can be, absolute otherwise; absolute paths stay).
void rebase_scene_files(toml::table& root, const std::string& from, const std::string& to);

/// The text of a scene file holding `root`: the line "# comment", then the tables as toml++
/// formats them (strings always in "...", never literal '...'). load_scene reads it back.
std::string scene_file_text(const toml::table& root, std::string_view comment);

/// Writes scene_file_text(root, comment) to `path` atomically (a temporary, then a rename).
void write_scene_file(const std::string& path, const toml::table& root, std::string_view comment);

struct Scene {
  std::string path;  ///< the scene file, or "built-in"
  /// The files the scene file names (scene_file_refs), paths resolved against its folder as
  /// the reader resolves them; empty for the built-in scene.
  std::vector<SceneFileRef> files;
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

/// Reads a [sun] table (null: an empty one) into `sun` as load_scene reads a scene file's:
/// the keys absent keep their values in `sun`; every key's type, range and message are the
/// file's ("<file>: sun.key ..."; unknown keys refused); a relative `mask` resolves against
/// `dir` and must exist. A host changes a scene's sun through it (Python's Scene.set_sun).
void read_sun_table(const toml::table* table, const std::string& file, const std::string& dir, Sun& sun);
/// The same for a [render] table (`size = [w, h]`, spp, seed, camera, background).
void read_render_table(const toml::table* table, const std::string& file, RenderSettings& render);

/// The scalar keys of a scene file's [render] and [sun] (the one declaration of each: name,
/// range, unit, doc; the defaults are RenderSettings', Sun's and GoboControls' initialisers),
/// as hosts show them. load_scene reads and validates them from the same tables.
std::span<const ParamSpec> render_parameters();
std::span<const ParamSpec> sun_parameters();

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
Vec3 sample_texture(const Image& texture, float u, float v);

/// Sets up an interpolative material on `obj` (chiaro::prepare_interpolative on its
/// object-space and placed meshes): the layout at m.spacing in object units (0 = the
/// object-space bounding-box diagonal / 200) and m.brightness_path loaded if set. Throws
/// naming `what` (e.g. "scene.toml:9: object[1].material").
void prepare_interpolative(InterpolativeMaterial& m, const SceneObject& obj, const std::string& what);
/// The same on a mesh that is its own object space.
void prepare_interpolative(InterpolativeMaterial& m, const TriangleMesh& mesh, const std::string& what);

}  // namespace chiaro::render
