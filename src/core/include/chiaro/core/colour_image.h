// chiaro — the one rule for "is this image file linear light or sRGB-encoded"
// (docs/formats.md, "Data images and colour images").
//
// Data images (guides, masks, weights, regions) hold values and are never decoded. Colour
// images (beauty renders, exposures, composites, textures) are linear light in files whose
// samples are floating point (OpenEXR, float TIFF, Radiance HDR) and sRGB-encoded in 8/16-bit
// integer files (PNG, JPEG, integer TIFF). The rule is keyed on the header's sample format,
// never on the file's extension: every reader of a colour image (the renderer's textures,
// composite's exposures, Python's read_image(colour=True)) asks it, and so reads a file the
// same way.
#pragma once

#include <string>

#include "chiaro/core/image.h"

namespace chiaro {

/// True when a colour image stored as `header` declares holds linear light (floating-point
/// samples); false when it holds sRGB-encoded values (8/16-bit integer samples).
bool stored_linear(const ImageHeader& header);

/// stored_linear of the file's header (read without decoding the pixels; read_image_header's
/// errors).
bool stored_linear(const std::string& path);

}  // namespace chiaro
