#include "chiaro/composite/exif.h"

#include <OpenImageIO/imageio.h>


#include <cctype>
#include <cstdio>
#include <filesystem>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"
#include "chiaro/core/quiet.h"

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
  if (image.empty()) throw Error("cannot write image '" + path + "': image is empty");
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  const OIIO::TypeDesc type = ext == ".exr" ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
  write_atomically(path, [&](const std::string& tmp) {
    auto out = OIIO::ImageOutput::create(tmp);
    if (!out) throw Error("cannot write image '" + path + "': " + one_line(OIIO::geterror()), ErrorKind::Io);
    OIIO::ImageSpec spec(image.width, image.height, image.channels, type);
    spec.attribute("ExposureTime", float(seconds));
    if (!out->open(tmp, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data()) || !out->close()) {
      throw Error("cannot write image '" + path + "': " + one_line(out->geterror()), ErrorKind::Io);
    }
  });
}

}  // namespace chiaro
