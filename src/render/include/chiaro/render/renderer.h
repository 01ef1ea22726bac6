// chiaro render — an Embree 3 ray tracer for the scene under a masked sun (docs/algorithms.md §4).
//
// Per pixel, `spp` stratified samples (an n x m jittered grid; the pixel centre when spp
// is 1). Each sample traces a primary ray and, where the surface faces the sun, a shadow
// ray towards a point of the sun's disk (its centre when spp is 1: hard shadows):
//   sun     = albedo/pi * E * max(0, n.l) * visibility * mask(P)     E = intensity * colour
//   ambient = albedo * mix(ground, sky, (1 + n.y)/2)
//   beauty  = sun + ambient  (background where nothing is hit)
// mask(P) is the light mask looked up by projecting P along the sun direction onto the
// mask plane (light_mask.h). Randomness comes from (seed, pixel, sample) only, and each
// pixel is computed independently, so the image is the same bytes for any thread count.
//
// Threads: a Renderer runs on the ExecutionContext it is given (a reference it keeps: the
// context must outlive the Renderer). Its BVH build is joined by the context's threads only
// (Embree's TBB arena gets no TBB worker threads), so a Renderer starts no thread of its
// own and leaves TBB's process-wide limit alone unless the context opts in
// (ProcessThreads::Limit); see docs/threads.md.
//
// Thread safety: one Renderer is used by one thread at a time, except pick() and
// object_ids() (const), which may run from several threads at once. Different Renderers
// may render at the same time from different threads, on one context or several (their
// rows take turns on a shared context's pool).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "chiaro/core/context.h"
#include "chiaro/core/image.h"
#include "chiaro/render/light_mask.h"
#include "chiaro/render/scene.h"

namespace chiaro::render {

/// Where rays start and how they spread.
struct View {
  bool orthographic = false;
  Vec3 position, right, up, forward;  ///< orthonormal; image x along right, y along -up
  float half_height = 1;  ///< tan(fov/2) (perspective) or half the view height (orthographic)
  float aspect = 1;       ///< width / height
};

/// The view of a scene camera for an image of width x height.
View camera_view(const Camera& camera, int width, int height);

/// The orthographic view from the sun framed exactly as the mask plane: rays start on the
/// sun's side of the scene (`lift` world units from the plane) and travel along forward.
View light_view(const MaskFrame& frame, float lift);

/// The AOV channels of a render, in this order (OpenEXR layer.channel names):
/// beauty.R/G/B/A, sun.R/G/B, sun_unmasked.R/G/B, ambient.R/G/B, mask.R/G/B,
/// albedo.R/G/B, N.X/Y/Z, Z, s.Y/A, gobo_uv.R/G/B. Colours are pixel averages; A is the hit
/// coverage; N is the normalised average normal of the hits (world space, facing the
/// camera); Z is the nearest hit's depth along the view direction (+inf where nothing is
/// hit); s.Y is the interpolative material's brightness (premultiplied by s.A, the share of
/// samples on interpolative surfaces). gobo_uv is where the sun's samples looked the mask
/// up, as an STMap (Nuke's convention, v up): R = u = mu, G = v = 1 - mv of
/// LightMask::lookup_position, averaged over the pixel's samples that looked it up, B = the
/// share of such samples: those whose sun term went through the mask (a Lambert surface
/// facing the sun, not shadowed: exactly the samples that add to sun_unmasked), with a
/// mask; u = v = 0 where none did.
std::vector<std::string> aov_channel_names();
enum Aov : int {
  kBeauty = 0,
  kAlpha = 3,
  kSun = 4,
  kSunUnmasked = 7,
  kAmbient = 10,
  kMask = 13,
  kAlbedo = 16,
  kNormal = 19,
  kDepth = 22,
  kBrightness = 23,
  kBrightnessCoverage = 24,
  kGoboUv = 25,
  kAovChannels = 28
};

/// Groups of AOV channels a render may fill (RenderOptions::aovs), as bits: kAovsBeauty is
/// beauty.R/G/B/A, kAovsSun sun.R/G/B, ..., kAovsBrightness s.Y and s.A, kAovsGoboUv
/// gobo_uv.R/G/B. An image of a selection holds the chosen groups' channels in
/// aov_channel_names() order (named), so beauty.R is channel 0 whenever the beauty is chosen.
enum AovGroups : unsigned {
  kAovsBeauty = 1u << 0,
  kAovsSun = 1u << 1,
  kAovsSunUnmasked = 1u << 2,
  kAovsAmbient = 1u << 3,
  kAovsMask = 1u << 4,
  kAovsAlbedo = 1u << 5,
  kAovsNormal = 1u << 6,
  kAovsDepth = 1u << 7,
  kAovsBrightness = 1u << 8,
  kAovsGoboUv = 1u << 9,
  kAovsAll = (1u << 10) - 1
};
/// The channel names of a selection (aov_channel_names() for kAovsAll).
std::vector<std::string> aov_channel_names(unsigned groups);

/// How interpolative objects show (the seed's three views): the edited brightness, the
/// default brightness f_s, or plain Lambert shading with the moderate texture as albedo.
enum class BrightnessView { Edited, Default, Lambert };

/// The largest image side and samples per pixel a render takes (the CLI's --size and
/// --spp caps; Renderer::render refuses more, so every host has them).
inline constexpr int kMaxRenderSize = 32768;
inline constexpr int kMaxSpp = 4096;

struct RenderOptions {
  int width = 960, height = 540;  ///< [1, kMaxRenderSize]
  int spp = 4;                    ///< [1, kMaxSpp]
  std::uint64_t seed = 1;
  BrightnessView brightness = BrightnessView::Edited;
  /// The AOV groups to fill (AovGroups bits, at least one): the image holds only their
  /// channels, the others are neither allocated nor computed. Default: all of them.
  unsigned aovs = kAovsAll;
};

struct RenderStats {
  std::uint64_t primary_rays = 0, shadow_rays = 0;  ///< of the rows done
  int rows_done = 0;      ///< rows [0, rows_done) of the image are rendered
  bool complete = false;  ///< rows_done == height (false: cancelled)
};

/// Ownership: the Renderer borrows the scene (`const Scene&`, held by pointer): the scene
/// must outlive the Renderer, and its objects and their placed meshes must not change
/// while it lives (the BVH is built from them once). Between calls (never during one), the
/// caller may change the sun, the lights, the ambient fill, the cameras and the
/// interpolative materials' appearance and edits; each call reads them anew. The
/// Renderer owns the BVH and the cache of the default brightness f_s per interpolative
/// object: f_s depends on the sun direction, the [[light]]s, the light mask and the
/// material's curve and layout, and is recomputed (by render(), initialise_brightness()
/// or default_brightness()) exactly when one of them differs from what the cached values
/// were computed from. It never writes to the scene.
///
/// Thread safety: one call at a time on a Renderer (render, initialise_brightness and
/// default_brightness fill the cache); pick, object_ids and light_view_lift are const
/// and may run concurrently with each other, not with the others.
class Renderer {
 public:
  /// Builds the Embree scene (BVH) of the scene's objects, on `context`'s threads. Keeps
  /// references to `scene` and `context`: both must outlive the Renderer.
  Renderer(const Scene& scene, ExecutionContext& context);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Renders the AOV image (the channels of options.aovs, named). `mask` may be null
  /// (white); it lights the sun term and, for interpolative objects in the default or
  /// (unedited) edited view, the default brightness, which is brought up to date first
  /// (not cancellable: call initialise_brightness first for that).
  /// Cancellation keeps what is done: `job` is polled before every row, so a cancelled
  /// render stops within one row (per thread) and returns the image with rows
  /// [0, stats->rows_done) rendered and the others 0, stats->complete = false (it does not
  /// throw). Without `stats`, a caller tells by job.cancelled(). Progress ("row R/H",
  /// fraction = rows done / height) is reported on the calling thread after each band of
  /// rows and ends at 1 for a complete image.
  Image render(const View& view, const RenderOptions& options, const LightMask* mask,
               RenderStats* stats = nullptr, const Job& job = {});

  /// A camera sample the sun lights directly: what the shot pull-back counts (shot.h).
  struct SunSample {
    std::uint32_t pixel = 0;  ///< y * width + x
    Vec3 position;            ///< the primary hit
  };
  /// The samples of render(view, options, mask) whose sun AOV a light mask scales: the
  /// primary hit is on a Lambert object (interpolative objects show brightness, no sun
  /// term, in the edited and default views), faces the sun, its shadow ray is unoccluded
  /// and its sun term is > 0. Same rays, same sampling (seed, spp) as render(); in pixel
  /// order, then sample order, the same for any thread count. Needs no default
  /// brightness. Cancellation: throws Error(ErrorKind::Interrupted) within one row.
  /// Progress as render()'s.
  std::vector<SunSample> sun_samples(const View& view, const RenderOptions& options, RenderStats* stats = nullptr,
                                     const Job& job = {});

  /// Brings f_s of every interpolative object up to date for the scene's sun and lights
  /// and `mask` (null: unmasked): the Lambert term of the sun with shadows and the mask,
  /// plus the scene's [[light]]s with shadows, through the object's shading curve.
  /// Objects whose inputs did not change since their last computation are not
  /// recomputed. The scene is not changed: objects without edits show f_s in the edited
  /// view. Cancellation: throws Error(ErrorKind::Interrupted) within one band of samples
  /// (see brightness.h); the objects done before keep their new default brightness, the
  /// others are as they were. Progress spans the objects recomputed and ends at 1.
  void initialise_brightness(const LightMask* mask, const Job& job = {});

  /// f_s of object `object`'s samples (MeshColors order of its material's samples), up to
  /// date for `mask` as initialise_brightness. Valid until the next call that refreshes
  /// this object. Throws chiaro::Error for an object without the interpolative material.
  const std::vector<float>& default_brightness(std::size_t object, const LightMask* mask);

  /// How many times f_s has been computed for an object by this Renderer (one per object
  /// and refresh that found its inputs changed).
  std::uint64_t brightness_computations() const;

  /// The surface seen through continuous image position (x, y) (pixels, origin at the
  /// top-left corner) of a width x height image of `view`.
  struct Pick {
    bool hit = false;
    unsigned object = 0, triangle = 0;
    float u = 0, v = 0;  ///< Embree's barycentrics
    Vec3 position;
  };
  Pick pick(const View& view, int width, int height, float x, float y) const;

  /// The object seen at each pixel centre (object index + 1; 0 = nothing), for ID masks.
  std::vector<int> object_ids(const View& view, int width, int height) const;

  /// Distance from the scene's bounding sphere: how far above the mask plane the light
  /// view's rays start so that every object lies ahead of them.
  float light_view_lift(const MaskFrame& frame) const;

  int threads() const;
  ExecutionContext& context() const;
  /// The scene it traces (borrowed at construction).
  const Scene& scene() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// An ID mask: object i's pixels in colour i of red, green, blue, yellow, magenta, cyan,
/// white, then further distinct hues; nothing hit is black. Not antialiased: every pixel
/// holds exactly one of these colours (an index mask for `chiaro composite`).
Image id_mask(const std::vector<int>& ids, int width, int height);
/// The ID mask's colour of object i (as "#rrggbb").
std::string id_colour(std::size_t object);

/// The beauty of an AOV image as sRGB-encoded RGB (for PNG/JPEG output).
Image beauty_srgb(const Image& aovs);

/// The channels of a render's OpenEXR file: the beauty again as the main (unnamed) layer
/// R, G, B, A (what Nuke, viewers and `oiiotool in.exr -o out.png` show by default; A is
/// the primary-hit coverage, as beauty.A), then every AOV in aov_channel_names() order.
std::vector<std::string> exr_channel_names();
/// The AOV image laid out as exr_channel_names().
Image exr_image(const Image& aovs);
/// Writes an AOV image as OpenEXR (exr_image). `half`: the colour channels (R, G, B, A and
/// the colour layers, s.Y and s.A) as 16-bit half floats, Z, N.X/Y/Z and gobo_uv.R/G/B
/// still 32-bit float (depth, normals and mask positions need the precision); otherwise
/// all 32-bit float. Atomic.
void write_aov_exr(const std::string& path, const Image& aovs, bool half = false);
/// Writes a render as its file's extension asks: .exr as write_aov_exr (`half` as there);
/// any other image format as the sRGB-encoded beauty (beauty_srgb). `path` may be a
/// temporary path of a FileSet (it keeps the destination's extension). Atomic.
void write_render_image(const std::string& path, const Image& aovs, bool half = false);

}  // namespace chiaro::render
