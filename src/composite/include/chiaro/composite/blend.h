// chiaro composite — blending exposures under weight maps (docs/algorithms.md §6).
//
// Conventions: exposures are linear-light Images of one size and channel count (any
// count; all channels blended alike); weights are 1-channel Images of that size, >= 0,
// summing to 1 at every pixel (weights.h). Blenders take the exposures one at a time, so
// memory stays at one accumulated pyramid plus one exposure's pyramids, whatever their
// number. Work is split over the ThreadPool by rows; each output value is computed by the
// same operations in the same order for any number of threads, so the result is
// byte-identical for any pool size.
//
// Pyramid (Burt & Adelson 1983, "A multiresolution spline"): the Laplacian pyramid of each
// exposure is weighted by the Gaussian pyramid of its weight map and summed level by
// level, then the sum is collapsed; so a seam is blended over a width proportional to each
// band's wavelength and vanishes at every scale. Filter: the separable 5-tap binomial
// (1 4 6 4 1)/16, edges clamped (replicated); level l+1 is (w+1)/2 x (h+1)/2 of level l.
// Where a weight map is zero along a row, that exposure's work on it is skipped (exactly:
// it would add 0).
//
// Alpha: the plain per-pixel weighted sum.
#pragma once

#include <memory>
#include <string>

#include "chiaro/core/image.h"
#include "chiaro/core/thread_pool.h"

namespace chiaro {

enum class BlendMode { Pyramid, Alpha };

/// "pyramid" or "alpha"; throws chiaro::Error naming `option` otherwise.
BlendMode parse_blend_mode(const std::string& text, const std::string& option);

/// Pyramid levels (reductions) for a size when not given: halve while the smaller side of
/// the next level is at least 12 px (4000x3000 -> 8 reductions, top 16x12; 1080x720 -> 6,
/// top 17x12), so the coarsest band spans about 1/16 of the image.
int auto_pyramid_levels(int width, int height);

/// How far (output pixels, along x or y) a pyramid of `levels` reductions carries a change
/// of the weights: 4 (2^levels - 1), as the reduce filter reaches 2 samples of each level
/// and the expand 1 (levels 1, 2, 3, 4: 4, 12, 28, 60 px). A pixel farther than this from
/// every change of the weights is that exposure's value (up to rounding).
int pyramid_reach(int levels);

/// The most levels whose reach stays within `px` pixels (0 when even 1 level reaches farther).
int levels_within(double px);

class Blender {
 public:
  virtual ~Blender() = default;
  /// Adds one exposure under its weight map (sizes must match the blender's: checked).
  virtual void add(const Image& exposure, const Image& weight) = 0;
  /// The blended image; the blender is spent afterwards.
  virtual Image finish() = 0;
};

class PyramidBlender final : public Blender {
 public:
  /// levels: number of reductions, 0 = auto_pyramid_levels; clamped so that the top level
  /// is at least 1x1.
  PyramidBlender(int width, int height, int channels, ThreadPool& pool, int levels = 0);
  int levels() const { return int(acc_.size()) - 1; }
  void add(const Image& exposure, const Image& weight) override;
  Image finish() override;

 private:
  ThreadPool& pool_;
  std::vector<Image> acc_;     ///< Laplacian pyramid of the blend, levels 0..L
  std::vector<Image> gauss_;   ///< scratch: the exposure's Gaussian pyramid, levels 1..L (index 0 unused)
  std::vector<Image> wgauss_;  ///< scratch: the weight's Gaussian pyramid, levels 1..L
};

class AlphaBlender final : public Blender {
 public:
  AlphaBlender(int width, int height, int channels, ThreadPool& pool);
  void add(const Image& exposure, const Image& weight) override;
  Image finish() override;

 private:
  ThreadPool& pool_;
  Image acc_;
};

std::unique_ptr<Blender> make_blender(BlendMode mode, int width, int height, int channels, ThreadPool& pool,
                                      int levels = 0);

/// Blends all at once (tests, small images): make_blender, add each, finish.
Image blend_exposures(const std::vector<Image>& exposures, const std::vector<Image>& weights, BlendMode mode,
                      ThreadPool& pool, int levels = 0);

/// Gaussian blur in place, standard deviation `sigma` in pixels (0 = nothing), separable,
/// kernel radius ceil(3 sigma), edges clamped; the kernel sums to 1, so normalised weight
/// maps stay normalised. Deterministic for any pool size.
void gaussian_blur(Image& image, double sigma, ThreadPool& pool);

/// The 1-level reduce and expand of the pyramid (exposed for tests): reduce halves with
/// the binomial filter; expand doubles to width x height (the interpolating 2x filter).
Image pyramid_reduce(const Image& image, ThreadPool& pool);
Image pyramid_expand(const Image& image, int width, int height, ThreadPool& pool);

}  // namespace chiaro
