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
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error("cannot read image '" + path + "': no such file");
  if (std::filesystem::is_directory(path, ec)) throw Error("cannot read image '" + path + "': is a directory");
  if (std::filesystem::file_size(path, ec) == 0) throw Error("cannot read image '" + path + "': file is empty");
  SilenceStderr quiet;
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    const std::string why = one_line(OIIO::geterror());
    throw Error("cannot read image '" + path + "': " + (why.empty() ? "unknown format" : why));
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
    throw Error("cannot read image '" + path + "': zero-size image");
  }
  ImageFileInfo info;
  info.width = spec.width;
  info.height = spec.height;
  info.channels = spec.nchannels;
  info.is_float = spec.format.is_floating_point();
  const float t = spec.get_float_attribute("ExposureTime", 0.0f);
  if (t > 0.0f) info.exposure_time = double(t);
  in->close();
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
