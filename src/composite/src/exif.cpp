#include "chiaro/composite/exif.h"

namespace chiaro {

ImageFileInfo read_image_info(const std::string& path) {
  // The one checked open of core's image reader: the same formats, size limits and messages.
  const ImageHeader header = read_image_header(path);
  ImageFileInfo info;
  info.width = header.width;
  info.height = header.height;
  info.channels = header.channels;
  info.is_float = header.is_float;
  if (header.exposure_time > 0.0) info.exposure_time = header.exposure_time;
  return info;
}

void write_image_with_exposure_time(const std::string& path, const Image& image, double seconds) {
  write_image_with_exposure(path, image, seconds);
}

}  // namespace chiaro
