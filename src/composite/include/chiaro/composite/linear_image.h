// chiaro composite — images in linear light.
//
// Convention: 8/16-bit files (PNG, JPEG, integer TIFF) hold sRGB-encoded values; float
// files (OpenEXR, float TIFF) hold linear values. Colour channels are decoded/encoded,
// an alpha channel (the 2nd of 2, the 4th and later of 4+) is left as it is. The sRGB
// curve is core's (srgb_to_linear / linear_to_srgb in chiaro/core/colour.h), in double
// precision; which files are float is core's rule too (writes_float_samples).
#pragma once

#include <string>

#include "chiaro/core/image.h"
#include "chiaro/core/thread_pool.h"

namespace chiaro {

/// Number of colour channels of an image with `channels` channels: 1 for grey and
/// grey+alpha, 3 for RGB and RGBA (and more).
int colour_channels(int channels);

/// Decodes the colour channels of an 8/16-bit image in place (values clamped to [0,1]
/// first). Values on the 16-bit grid (every 8-bit and 16-bit file value) come from a
/// 65536-entry table computed in double precision, others from the formula.
void decode_srgb(Image& image, ThreadPool& pool);
/// Encodes the colour channels in place (clamping to [0,1]; alpha is clamped too).
void encode_srgb(Image& image, ThreadPool& pool);

/// read_image, then decode_srgb unless the file holds float data.
Image read_linear_image(const std::string& path, ThreadPool& pool);

/// Writes a linear image: OpenEXR (and TIFF with depth Float) as linear float, PNG/TIFF/
/// JPEG sRGB-encoded at `depth` (UInt16 for 16-bit PNG/TIFF; JPEG is always 8-bit).
/// Atomic (write_image).
void write_linear_image(const std::string& path, Image linear, PixelDepth depth, ThreadPool& pool);

}  // namespace chiaro
