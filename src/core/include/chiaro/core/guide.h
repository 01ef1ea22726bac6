// chiaro — the guide image: what the artist wants bright (1) and dark (0).
//
// Any input image is reduced to its HSV value V = max(R, G, B) of the colour channels
// (alpha, and any channel past the third, is ignored; a 1- or 2-channel image is grey +
// alpha). Values are clamped to [0,1] (an EXR may hold more). The guide is then
// resampled with filtering to the rendering size.
#pragma once

#include <string>

#include "chiaro/core/image.h"

namespace chiaro {

/// HSV value of every pixel, as a 1-channel image in [0,1].
Image value_channel(const Image& image);

/// Resamples a V image to width x height (when they are > 0 and differ), clamped to [0, 1];
/// on `context`'s pool when given (the same bytes for any thread count: resize_image).
Image fit_guide(Image value, int width, int height, ExecutionContext* context = nullptr);
/// fit_guide into `buffer` when it is width x height x 1 (made while the file was read: at
/// 8192² 268 MB whose first touch then overlaps the reading); the same bytes.
Image fit_guide(Image value, int width, int height, ExecutionContext* context, Image buffer);

/// Reads `path`, reduces it to V and resamples it to width x height (when they are > 0;
/// otherwise keeps the file's size). Throws chiaro::Error naming the path.
Image load_guide(const std::string& path, int width = 0, int height = 0);

/// The largest side of a guide: PatternParams::kMaxSize, the CLI's --size cap.
inline constexpr int kMaxGuideSize = 8192;

/// The built-in guide sketch, after the seed's Lucy sketch: a bright ellipse (the lit
/// statue) fading through partial shade into shadow, and two small bright gaps.
/// Resolution independent: the same sketch at any size. Throws chiaro::Error (Input)
/// unless width and height are in [1, kMaxGuideSize].
Image builtin_guide(int width, int height);

}  // namespace chiaro
