// chiaro composite — several exposures of one scene blended into one image under a
// painted mask (docs/algorithms.md §6, the seed's §4.1 and Figure 4.3).
//
// Pipeline: read the headers of all exposures (sizes must agree) -> weight maps from the
// index mask or the grey weight masks at the exposures' size (weights.h) -> optional
// feather (a Gaussian blur of the weights) -> for an index mask, the bounded transition
// (below) -> each exposure read, decoded to linear light
// (linear_image.h), optionally scaled by its EXIF exposure time, and added to the blender
// (blend.h) -> the blend, negative values (undershoot of the pyramid at extreme seams)
// clamped to 0, and the pixels outside the transition band set to their exposure's value.
//
// Bounded transition (index masks): multi-band blending spreads a seam over a width that
// grows with the coarsest band (1/16 of the image by default), so between very different
// exposures the dark side of a hard mask edge is lit up far from it (a halo). With an
// index mask, a pixel farther than `transition` px from every pixel of another exposure
// (unblended_exposures) is its exposure's value exactly, and the pyramid's levels are
// capped so that its reach (pyramid_reach) plus the feather's (3 sigma) fits within the
// transition: the blend happens in that band only, continuously. Every user error is detected before any exposure's pixels are blended and
// throws chiaro::Error naming the file or option. Byte-identical for any pool size.
// Thread safety: composite_files and composite_images calls may run concurrently from several threads (they
// share nothing but the context, whose pool they take turns on).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "chiaro/composite/blend.h"
#include "chiaro/composite/weights.h"
#include "chiaro/core/context.h"
#include "chiaro/core/image.h"

namespace chiaro {

struct CompositeParams {
  std::vector<std::string> exposures;  ///< at least two images of one size and channel count
  /// Either an index mask ...
  std::string mask;
  std::vector<Rgb> mask_colours;  ///< one per exposure, in order; empty: default_mask_colours
  double mask_tolerance = 0.1;           ///< RGB distance, see weights.h; [0, 2]
  /// ... or one grey weight mask per exposure.
  std::vector<std::string> weights;
  BlendMode blend = BlendMode::Pyramid;
  /// Standard deviation (sigma), in output pixels, of a Gaussian blur of the weight maps
  /// before blending (kernel radius 3 sigma); 0 = none. [0, 1000]
  double feather = 0.0;
  int levels = 0;  ///< pyramid reductions, 0 = auto_pyramid_levels; [0, 30]; capped by the transition
  /// Index masks: the half-width in output pixels of the band around the mask's edges in
  /// which exposures blend; farther from an edge every pixel is its exposure's, exactly.
  /// 0 = unbounded (the full multi-band blend, halos and all). [0, 10000]; the feather's
  /// reach, ceil(3 sigma), must fit within it.
  double transition = 16.0;
  /// Divide each linear exposure by its EXIF ExposureTime relative to the first
  /// (exposure i is multiplied by t_0 / t_i); every file must have one.
  bool normalize_exposure = false;

  /// Throws chiaro::Error naming the option (counts, ranges, mask/weights both or neither).
  void validate() const;
};

/// The composite in linear light, channels as the exposures, on `context`'s threads.
/// Units of work: each exposure (read and added to the blend), then the blend's finish;
/// `job` is polled before each, and progress reported after each ("exposure I/N" at
/// I/(N+1), then 1 "blended"). A cancellation throws Error(ErrorKind::Interrupted) within
/// one unit (a blend of some of the exposures is no result).
Image composite_files(const CompositeParams& params, ExecutionContext& context, const Job& job = {});

/// The same for images in memory (a host's arrays): exposures[i] is the linear-light image
/// that params.exposures[i] names (the names are for messages only; no file is read), with
/// `mask` the index mask (as a mask file's stored values) when params.mask names one, else
/// weights[i] the grey weight mask params.weights[i] names. Every check of composite_files
/// applies (sizes, channel counts, the masks' colours); exposures must hold finite values;
/// normalize_exposure is refused (it needs the files' EXIF). For the pixels composite_files
/// reads from the same files (read_linear_image, read_image), the result is the same bytes.
Image composite_images(const CompositeParams& params, const std::vector<Image>& exposures, const Image* mask,
                       const std::vector<Image>& weights, ExecutionContext& context, const Job& job = {});

}  // namespace chiaro
