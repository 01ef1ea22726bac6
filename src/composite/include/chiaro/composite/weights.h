// chiaro composite — per-exposure weight maps from a painted mask (docs/algorithms.md §6).
//
// A weight map is a 1-channel Image at the output size; the maps of one composite are
// normalised: at every pixel they are >= 0 and sum to 1.
//
// Index masks (the seed's Figure 4.3): one colour per exposure, compared with the mask's
// stored values (no colour-space conversion; a grey mask reads as R = G = B), as
// Euclidean distances in RGB with channels in [0, 1]. Every pixel selects the exposure of
// the nearest listed colour (ties: the earlier colour). A pixel is *unlisted* (an error)
// when it lies farther than `tolerance` from every listed colour *and* from every
// straight segment between two listed colours, so antialiased or JPEG-blurred edges
// between two colours are accepted and go to the nearer one. Default tolerance 0.1
// (about 25 levels of 255 along one channel).
//
// Weight masks: one grey image per exposure (the first channel of a grey image, the
// mean of R, G, B otherwise; values as stored, negative ones count as 0), normalised per
// pixel.
//
// A mask at another size than the output is resampled (resize_image: a filtered resize);
// an index mask is resampled as one-hot weights, so the result has soft edges there.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "chiaro/core/colour.h"
#include "chiaro/core/image.h"

namespace chiaro {


/// "#ff00ff,#ffff99,..." (commas, optional spaces; "#rgb" allowed). Throws chiaro::Error
/// naming `option` and the bad item.
std::vector<Rgb> parse_mask_colours(const std::string& text, const std::string& option);

/// The default colours for `count` exposures: red, green, blue, yellow, magenta, cyan,
/// white, black (the first `count`). Throws chiaro::Error if count > 8.
std::vector<Rgb> default_mask_colours(int count);

/// "#rrggbb" of a colour (rounded to 8 bits), for messages.
std::string colour_text(const Rgb& colour);

/// Per-pixel exposure indices of an index mask, at the mask's size.
struct IndexMaskLabels {
  int width = 0, height = 0;
  std::vector<unsigned char> label;  ///< width * height exposure indices
  long unlisted = 0;                 ///< pixels farther than the tolerance (see above)
  int first_x = -1, first_y = -1;    ///< the first unlisted pixel in row-major order
  Rgb first_colour{};         ///< its colour
};
IndexMaskLabels classify_index_mask(const Image& mask, const std::vector<Rgb>& colours, double tolerance);

/// One weight map per colour at width x height. Throws chiaro::Error naming `name`, the
/// number of unlisted pixels and the first one if there are any.
std::vector<Image> index_mask_weights(const Image& mask, const std::string& name,
                                      const std::vector<Rgb>& colours, double tolerance, int width,
                                      int height);

/// One weight map per mask at width x height, normalised. Throws chiaro::Error naming
/// `what` (e.g. "weights"), how many pixels sum to zero, their bounding box and the
/// first one, if the weights sum to zero (<= 1e-6) anywhere.
std::vector<Image> grey_mask_weights(const std::vector<Image>& masks, const std::string& what, int width,
                                     int height);

/// Normalises weight maps in place (see grey_mask_weights for the error).
void normalise_weights(std::vector<Image>& weights, const std::string& what);

/// The bounded transition of an index mask: per pixel, the exposure k it takes unblended
/// (its exact value) because every pixel within `transition` output pixels (Euclidean
/// distance, the pixel itself included) has weight 1 for k (within 1e-4, which a
/// resampled mask's interior may miss by rounding); -1 in the band of `transition` px
/// around the mask's edges, where the blend happens. Exact Euclidean distance transform.
std::vector<int> unblended_exposures(const std::vector<Image>& weights, double transition);

}  // namespace chiaro
