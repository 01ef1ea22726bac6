#include "chiaro/core/image.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>


#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"
#include "chiaro/core/exr.h"
#include "chiaro/core/quiet.h"

namespace chiaro {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

int channel_index(const Image& image, const std::string& name) {
  for (std::size_t c = 0; c < image.channel_names.size(); ++c) {
    if (image.channel_names[c] == name) return int(c);
  }
  return -1;
}

Image read_image(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error("cannot read image '" + path + "': no such file");
  if (std::filesystem::is_directory(path, ec)) throw Error("cannot read image '" + path + "': is a directory");
  if (std::filesystem::file_size(path, ec) == 0) throw Error("cannot read image '" + path + "': file is empty");
  SilenceStderr quiet;
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    std::string why = one_line(OIIO::geterror());
    throw Error("cannot read image '" + path + "': " + (why.empty() ? "unknown format" : why));
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
    throw Error("cannot read image '" + path + "': zero-size image");
  }
  Image img(spec.width, spec.height, spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data())) {
    throw Error("cannot read image '" + path + "': " + one_line(in->geterror()));
  }
  img.channel_names.assign(spec.channelnames.begin(), spec.channelnames.end());
  in->close();
  return img;
}

namespace {

// write_image and write_exr: `type` for every channel, or `channel_types` (one per
// channel) for OpenEXR.
void write_typed(const std::string& path, const Image& image, OIIO::TypeDesc type,
                 const std::vector<OIIO::TypeDesc>& channel_types) {
  const std::string ext = lower_extension(path);
  write_atomically(path, [&](const std::string& tmp) {
    auto out = OIIO::ImageOutput::create(tmp);
    if (!out) throw Error("cannot write image '" + path + "': " + OIIO::geterror(), ErrorKind::Io);
    OIIO::ImageSpec spec(image.width, image.height, image.channels, type);
    if (!channel_types.empty()) spec.channelformats = channel_types;
    if (!image.channel_names.empty()) {
      if (int(image.channel_names.size()) != image.channels) {
        throw Error("cannot write image '" + path + "': " + std::to_string(image.channel_names.size()) +
                    " channel names for " + std::to_string(image.channels) + " channels");
      }
      spec.channelnames.assign(image.channel_names.begin(), image.channel_names.end());
      spec.alpha_channel = -1;
      spec.z_channel = -1;
      for (int c = 0; c < image.channels; ++c) {
        if (image.channel_names[c] == "A") spec.alpha_channel = c;
        if (image.channel_names[c] == "Z") spec.z_channel = c;
      }
    }
    if (ext == ".exr" || type == OIIO::TypeDesc::FLOAT) spec.attribute("compression", "zip");
    // No time stamp (OpenEXR's capDate): the same content is the same bytes.
    if (ext == ".exr") spec.attribute("DateTime", "");
    // zlib level 1: several times faster than the default 6 for ~10% larger masks
    // (an animation writes a frame every few tens of milliseconds).
    if (ext == ".png") spec.attribute("png:compressionLevel", 1);
    if (!out->open(tmp, spec)) throw Error("cannot write image '" + path + "': " + out->geterror(), ErrorKind::Io);
    // Integer formats: OpenImageIO clamps float -> int conversion to [0,1].
    if (!out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data())) {
      throw Error("cannot write image '" + path + "': " + out->geterror(), ErrorKind::Io);
    }
    if (!out->close()) throw Error("cannot write image '" + path + "': " + out->geterror(), ErrorKind::Io);
  });
}

}  // namespace

void write_image(const std::string& path, const Image& image, PixelDepth depth) {
  if (image.empty()) throw Error("cannot write image '" + path + "': image is empty");
  const std::string ext = lower_extension(path);
  OIIO::TypeDesc type = OIIO::TypeDesc::UINT8;
  if (ext == ".exr") {
    type = OIIO::TypeDesc::FLOAT;
  } else if (ext == ".png" || ext == ".tif" || ext == ".tiff") {
    type = depth == PixelDepth::UInt16 ? OIIO::TypeDesc::UINT16
           : depth == PixelDepth::Float && ext != ".png" ? OIIO::TypeDesc::FLOAT
                                                          : OIIO::TypeDesc::UINT8;
  } else if (ext == ".jpg" || ext == ".jpeg") {
    type = OIIO::TypeDesc::UINT8;
  } else {
    throw Error("cannot write image '" + path + "': unsupported extension '" + ext +
                "' (use .png, .exr, .tif or .jpg)");
  }
  write_typed(path, image, type, {});
}

void write_exr(const std::string& path, const Image& image, const std::vector<bool>& half) {
  if (image.empty()) throw Error("cannot write image '" + path + "': image is empty");
  if (lower_extension(path) != ".exr") throw Error("cannot write image '" + path + "': expected a .exr file");
  if (int(half.size()) != image.channels) {
    throw Error("cannot write image '" + path + "': " + std::to_string(half.size()) + " channel types for " +
                std::to_string(image.channels) + " channels");
  }
  std::vector<OIIO::TypeDesc> types;
  bool any_float = false;
  for (bool h : half) {
    types.push_back(h ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    any_float = any_float || !h;
  }
  // spec.format: the widest channel type, as OpenImageIO expects with channelformats.
  write_typed(path, image, any_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF, types);
}

Image resize_image(const Image& image, int width, int height) {
  if (image.width == width && image.height == height) return image;
  OIIO::ImageSpec src_spec(image.width, image.height, image.channels, OIIO::TypeDesc::FLOAT);
  OIIO::ImageBuf src(src_spec, const_cast<float*>(image.pixels.data()));
  OIIO::ImageSpec dst_spec(width, height, image.channels, OIIO::TypeDesc::FLOAT);
  OIIO::ImageBuf dst(dst_spec);
  if (!OIIO::ImageBufAlgo::resize(dst, src, "blackman-harris", 0.0f, OIIO::ROI(), 1)) {
    throw Error("image resize failed: " + dst.geterror());
  }
  Image out(width, height, image.channels);
  dst.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, out.pixels.data());
  return out;
}

}  // namespace chiaro
