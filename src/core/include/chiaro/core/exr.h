// chiaro core — OpenEXR with a type per channel (render AOVs: colour as half floats,
// depth and normals as 32-bit floats). Implemented with write_image in image.cpp.
#pragma once

#include <string>
#include <vector>

#include "chiaro/core/image.h"

namespace chiaro {

/// Writes OpenEXR (`path` must end in .exr) with a type per channel: channel c as 16-bit
/// half float where `half[c]`, else 32-bit float (one entry per channel). Otherwise as
/// write_image: channel names, zip compression, no time stamp (the same image is the
/// same bytes), atomic. Throws chiaro::Error naming the path.
void write_exr(const std::string& path, const Image& image, const std::vector<bool>& half);

}  // namespace chiaro
