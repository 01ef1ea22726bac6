// chiaro render — the light mask plane and the projective lookup (docs/algorithms.md §4).
//
// The mask lies on a plane orthogonal to the sun. Its frame: `centre`, unit `right` and
// `up` in the plane (image x and -y), `forward` = -sun direction (the light's travel), and
// its size in world units. A world point P maps to plane coordinates
//   u = (P - centre).right / width + 1/2,   v = 1/2 - (P - centre).up / height,
// (u right, v down, [0,1]^2 on the plane), i.e. P is projected along the sun direction.
// Pixel (x, y) of a W x H mask covers u in [x/W, (x+1)/W): the light view renders exactly
// that frame, so a guide painted on it lines up pixel for pixel with the mask.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "chiaro/core/image.h"
#include "chiaro/core/image_grey8.h"
#include "chiaro/render/scene.h"
#include "chiaro/render/transform.h"

namespace chiaro::render {

struct MaskFrame {
  Vec3 centre, right, up, forward;
  float width = 1, height = 1;

  void project(Vec3 p, float& u, float& v) const {
    const Vec3 d = p - centre;
    u = dot(d, right) / width + 0.5f;
    v = 0.5f - dot(d, up) / height;
  }
  Vec3 point(float u, float v) const { return centre + right * ((u - 0.5f) * width) + up * ((0.5f - v) * height); }
};

/// The frame of the sun's mask plane. `aspect` (height / width) is used when
/// sun.plane_height is 0. Throws if sun.up is parallel to the sun direction.
MaskFrame mask_frame(const Sun& sun, double aspect);

/// The plane's aspect (height / width) for a mask of `mask_width` x `mask_height` pixels
/// (0 x 0: no mask). Throws, saying what was expected, when sun.plane_height disagrees
/// with the mask's aspect by more than 0.5%.
double plane_aspect(const Sun& sun, int mask_width, int mask_height, const std::string& mask_name);

/// The texels a point of the mask plane reads (LightMask::footprint_uv): up to four texel
/// indices (y * width + x, after the gobo's offset, rotation, scale and wrap) and their
/// weights, which sum to 1; count 0 where wrap "black" leaves the plane (the light is 0).
/// The renderer's look-up and the shot pull-back (shot.h) share it.
struct MaskFootprint {
  int count = 0;
  int index[4] = {0, 0, 0, 0};
  float weight[4] = {0, 0, 0, 0};
  float fx = 0, fy = 0;  ///< bilinear: the fractions between texels 0-1 (x) and 0-2 (y)
};

/// Where a W x H mask on `frame` is read, with the gobo's offset, rotation, scale, wrap and
/// filter: the texel arithmetic of LightMask, without the pixels (so the shot pull-back
/// can use it for a mask it has not made yet). Any thread.
class MaskLookup {
 public:
  MaskLookup() = default;
  MaskLookup(const MaskFrame& frame, const GoboControls& gobo, int width, int height);
  /// The texels point p (projected along the sun onto the plane) reads: bilinear 4 (texels
  /// x0,y0; x0+1,y0; x0,y0+1; x0+1,y0+1, wrapped, so an index may repeat), nearest 1, none
  /// outside the plane with wrap "black".
  MaskFootprint footprint(Vec3 p) const;
  /// The same in plane coordinates (u right, v down).
  MaskFootprint footprint_uv(float u, float v) const;
  /// The mask-image position (mu right, mv down; [0,1]^2 = the image) that plane point
  /// (u, v) reads, after the gobo's offset, rotation and scale, before the wrap.
  void position_uv(float u, float v, float& mu, float& mv) const;
  /// Where footprint(p) reads, as a position on the mask image: mu right, mv down, [0,1]^2
  /// = the image (pixel x covers mu in [x/W, (x+1)/W)), after offset, rotation, scale and
  /// the wrap: repeat and mirror fold it into [0, 1], clamp clamps it to the edge pixels'
  /// centres, black leaves it (outside [0, 1] the light is 0); with filter "nearest", the
  /// centre of the texel read. Sampling the image there (bilinear, edges clamped; nearest
  /// for filter "nearest") gives the look-up, except within half a pixel of a repeat's
  /// seam. The render's `gobo_uv` AOV.
  void lookup_position(Vec3 p, float& mu, float& mv) const;
  const MaskFrame& frame() const { return frame_; }
  const GoboControls& gobo() const { return gobo_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int wrap_index(int i, int n) const;
  MaskFrame frame_;
  GoboControls gobo_;
  int width_ = 1, height_ = 1;
  float cos_r_ = 1, sin_r_ = 0;
};

/// A light mask image with its frame and gobo controls; at(P) is the light's RGB
/// transmission at world point P (bilinear in the mask's pixels, or the nearest texel with
/// gobo.filter Nearest).
class LightMask {
 public:
  /// `image`: 1 (grey), 2 (grey + alpha, alpha ignored), 3 or 4 (RGB + alpha) channels,
  /// values as stored (a transmission in [0, 1]). Throws on non-finite values.
  /// The image is moved in and kept as it is where it can be: a grey mask stays one
  /// channel (a grey texel reads as three equal channels, so at() is the same as for the
  /// RGB mask of equal channels) and an RGB one three; grey + alpha and RGBA drop the
  /// alpha in place. No copy of the pixels is made.
  LightMask(Image image, const MaskFrame& frame, const GoboControls& gobo, const std::string& name);
  /// An 8-bit grey mask kept as its bytes (1 byte a texel): the same look-ups, to the bit,
  /// as the float image read_image makes of the same file (each texel grey8_value(v)).
  LightMask(Grey8Image image, const MaskFrame& frame, const GoboControls& gobo, const std::string& name);

  Vec3 at(Vec3 p) const;
  /// The lookup in plane coordinates (u right, v down), with the gobo controls applied.
  Vec3 at_uv(float u, float v) const;
  /// The texels at(P) reads and their weights (MaskLookup): at() is their weighted sum
  /// through invert, density and tint.
  MaskFootprint footprint(Vec3 p) const { return lookup_.footprint(p); }
  MaskFootprint footprint_uv(float u, float v) const { return lookup_.footprint_uv(u, v); }
  const MaskLookup& lookup() const { return lookup_; }

  /// Where at(p) looks the mask up on the mask image (MaskLookup::lookup_position).
  void lookup_position(Vec3 p, float& mu, float& mv) const { lookup_.lookup_position(p, mu, mv); }

  const MaskFrame& frame() const { return frame_; }
  const GoboControls& gobo() const { return gobo_; }
  int width() const { return image_.width; }
  int height() const { return image_.height; }
  /// The channels kept: 1 for a grey mask (1 or 2 channels given), 3 for a colour one.
  int channels() const { return image_.channels; }
  /// The bytes of the pixels kept: width x height x channels() floats, or one byte a texel
  /// for an 8-bit grey mask.
  std::size_t pixel_bytes() const { return image_.pixels.size() * sizeof(float) + grey8_.size(); }
  /// A 64-bit hash of everything at() depends on (pixels, frame, gobo controls): equal
  /// masks have equal fingerprints, a grey mask and the RGB mask of equal channels too
  /// (the renderer's default brightness is keyed by it). Computed on the first call (one
  /// pass over the pixels; only interpolative materials need it), then kept; any thread.
  std::uint64_t fingerprint() const;

 private:
  Vec3 texel(int index) const {
    if (!grey8_.empty()) {
      const float v = grey8_value(grey8_[std::size_t(index)]);
      return {v, v, v};
    }
    const float* p = image_.pixels.data() + std::size_t(index) * std::size_t(image_.channels);
    return image_.channels == 1 ? Vec3{p[0], p[0], p[0]} : Vec3{p[0], p[1], p[2]};
  }
  /// The grey value of texel i (one channel kept).
  float grey(std::size_t i) const { return grey8_.empty() ? image_.pixels[i] : grey8_value(grey8_[i]); }

  struct Fingerprint {
    std::once_flag once;
    std::uint64_t value = 0;
  };

  Image image_;  ///< 1 (grey) or 3 channels; with grey8_, the size alone (no pixels)
  std::vector<unsigned char> grey8_;  ///< an 8-bit grey mask's samples, or empty
  MaskFrame frame_;
  GoboControls gobo_;
  MaskLookup lookup_;
  /// Shared by copies (their pixels are the same); made on the first fingerprint().
  std::shared_ptr<Fingerprint> fingerprint_;
};

/// Reads a mask file (any image format) for `sun`; the frame follows from the sun and the
/// image's aspect (checked against sun.plane_height). Throws naming the file.
LightMask load_light_mask(const std::string& path, const Sun& sun);

}  // namespace chiaro::render
