// chiaro render — the shot pull-back: a painting over a camera's view turned into a
// mask-space guide Ḡ and a weight map n (docs/shot.md).
//
// Each camera sample that the sun lights directly (Renderer::sun_samples: a Lambert hit
// facing the sun, unshadowed) reads the mask as the renderer does (MaskLookup::footprint:
// texel weights w_k after the gobo's offset, rotation, scale and wrap) and adds w_k / spp
// to n(k) and w_k * V / spp to the sum behind Ḡ(k) = sum / n(k), V the painting's stored
// value at the sample's pixel. Then, for a mask T,
//   sum_k n(k) |T(k) - Ḡ(k)|  >=  sum over camera pixels of |V - sun / sun_unmasked|,
// with equality for a binary T at 1 spp with [sun] filter = "nearest".
// Deterministic: the same bytes for any thread count.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "chiaro/core/context.h"
#include "chiaro/core/image.h"
#include "chiaro/render/light_mask.h"
#include "chiaro/render/light_view_file.h"
#include "chiaro/render/renderer.h"

namespace chiaro {
struct PatternParams;  // chiaro/pattern/params.h
struct Pattern;        // chiaro/pattern/pattern_file.h
}

namespace chiaro::render {

struct ShotOptions {
  int mask_width = 0, mask_height = 0;  ///< the guide's (mask's) size, [1, LightViewFile::kMaxPixels]
  int width = 0, height = 0;            ///< the camera's image size (0 x 0: the scene's [render] size)
  int spp = 0;                          ///< samples per pixel (0: the scene's [render] spp)
  std::optional<std::uint64_t> seed;    ///< (none: the scene's [render] seed)
  /// Texels no camera sample reads (n = 0) get Ḡ = unseen_value (none: the n-weighted mean
  /// of Ḡ) and n = unseen_weight x the mean n of the seen texels (0: they stay free).
  std::optional<float> unseen_value;
  float unseen_weight = 0.02f;
};

struct ShotGuide {
  Image guide;   ///< mask_width x mask_height, 1 channel "Y": Ḡ in [0, 1]
  Image weight;  ///< mask_width x mask_height, 1 channel "Y": n (camera pixels per texel)
  MaskFrame frame;        ///< the mask plane the guide lies on
  bool scene_plane = true;  ///< true: the scene's plane (sun.plane_given); false: framed on the camera
  std::size_t samples = 0;  ///< sunlit camera samples counted
  std::size_t unseen = 0;   ///< texels without a sample (filled as ShotOptions says)
  float unseen_value = 0, unseen_weight = 0;  ///< what they were given
  /// Per texel (y * width + x): 1 where a sample reads it (n > 0), 0 where unseen.
  std::vector<std::uint8_t> seen;
  /// Over the seen texels: sum of n and of n * Ḡ (the sums behind the unseen defaults).
  double seen_weight_sum = 0, seen_value_sum = 0;
};

/// What the optimiser fits a shot with (`chiaro pattern --shot`, the studio's Shot
/// workspace, Blender's Fit to Shot): the guide (Ḡ) and the weight map (n) at the mask's size,
/// the unseen texels filled as [pattern] says.
struct ShotFitMaps {
  Image guide;   ///< mask size, 1 channel "Y", in [0, 1]
  Image weight;  ///< mask size, 1 channel "Y", >= 0 (PatternOptimizer::set_weight)
  float unseen_value = 0, unseen_weight = 0;  ///< what the unseen texels were given
  std::size_t unseen = 0;                     ///< how many there are
};

/// The seen texels keep Ḡ and n; a texel no sample reads (shot.seen = 0) gets guide =
/// params.unseen_value (-1: the n-weighted mean of Ḡ over the seen texels, seen_value_sum /
/// seen_weight_sum) and weight = params.unseen_weight x the mean n of the seen texels
/// (seen_weight_sum / their count). Throws chiaro::Error for a shot without seen texels or
/// parameters out of range (PatternParams::validate's messages).
ShotFitMaps shot_fit_maps(const ShotGuide& shot, const PatternParams& params);

/// The pull-back of `painting` (V, 1 channel, any size of the camera image's aspect: it is
/// resampled to the camera's image size, values clamped to [0, 1]) through `camera` of the
/// renderer's scene. The plane: the scene's (sun.plane_given; its height from the mask's
/// aspect unless sun.plane_height), else framed on the sunlit camera samples: their extent
/// on the plane, trimming 1% of them each side, grown to the mask's aspect. Throws
/// chiaro::Error for another aspect, a gobo with density != 1, invert or a tint (they
/// change what the light fraction means), or a camera that sees no sunlit Lambert surface;
/// Interrupted when `job` is cancelled. Progress: tracing, then 1.
ShotGuide shot_guide(Renderer& renderer, const Camera& camera, const Image& painting, const ShotOptions& options,
                     const Job& job = {});

/// The view file (VIEW.json) of a shot guide written as `image_name`.
LightViewFile shot_view_file(const Scene& scene, const ShotGuide& shot, const std::string& image_name);

/// Where a pattern lights a scene (docs/shot.md "Rendering the fit"): the one rule of every
/// host (`chiaro render --pattern`, Python's Renderer.render(pattern=...), the studio).
struct PatternPlane {
  /// The plane the pattern records (PATTERN.json "view", a shot fit's); none: the scene's.
  std::optional<MaskFrame> recorded;
  /// Non-empty when the scene gives a plane ([sun] centre, plane_width) that differs from the
  /// recorded one: a warning naming both (the recorded one wins); the host prints it.
  std::string warning;
};

/// The recorded plane wins over the scene's [sun] centre / plane_width / plane_height (the
/// pattern was fitted on it); a scene plane that differs gives `warning`. Throws
/// chiaro::Error naming `source` (the pattern's path, for messages) for a malformed "view"
/// or a scene sun direction other than the one the pattern was fitted for (the recorded
/// plane would misplace the light). A pattern without "view" lies on the scene's plane.
PatternPlane pattern_plane(const Pattern& pattern, const Scene& scene, const std::string& source);

/// A mask image on the plane `plane` says: the recorded plane (the image's aspect must be
/// the plane's, within 0.5%; else chiaro::Error naming `name` and the size expected), else
/// the scene's (plane_aspect's check). The gobo controls are the scene's.
LightMask pattern_light_mask(Image mask, const PatternPlane& plane, const Scene& scene, const std::string& name);

}  // namespace chiaro::render
