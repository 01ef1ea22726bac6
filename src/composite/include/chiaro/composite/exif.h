// chiaro composite — what a file's header says, without decoding its pixels.
#pragma once

#include <optional>
#include <string>

#include "chiaro/core/image.h"

namespace chiaro {

struct ImageFileInfo {
  int width = 0, height = 0, channels = 0;
  /// True for floating-point pixel data (OpenEXR, float TIFF, HDR): linear light.
  /// False for 8/16-bit integer data, which chiaro takes to be sRGB-encoded.
  bool is_float = false;
  /// EXIF ExposureTime in seconds (OpenImageIO's "ExposureTime" attribute), if present
  /// and positive.
  std::optional<double> exposure_time;
};

/// The file's header, through read_image_header (core/image.h). Throws chiaro::Error
/// (Input) naming `path` as read_image_header does (missing, empty, not PNG/JPEG/TIFF/
/// OpenEXR, no pixels, or larger than chiaro reads).
ImageFileInfo read_image_info(const std::string& path);

/// write_image (atomic, format from the extension, 8-bit unless OpenEXR) that also records
/// `seconds` as OpenImageIO's ExposureTime attribute (EXIF where the format has it, the
/// expTime attribute in OpenEXR), as a camera or a renderer would. For tests and renders:
/// core's write_image_with_exposure (image.h) with the default depth.
void write_image_with_exposure_time(const std::string& path, const Image& image, double seconds);

}  // namespace chiaro
