#include "chiaro/core/image.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>


#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string_view>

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

using namespace std::string_view_literals;

namespace {

// The formats chiaro reads, told by their first bytes (not the extension), each opened with
// its own OpenImageIO plugin: a hostile file reaches only these four decoders.
struct Signature {
  std::string_view magic;
  const char* plugin;  ///< OpenImageIO's format name, or nullptr: known but refused
  const char* name;    ///< for messages
};
constexpr Signature kSignatures[] = {
    {"\x89PNG\r\n\x1a\n"sv, "png", "PNG"},
    {"\xff\xd8\xff"sv, "jpeg", "JPEG"},
    {"II*\0"sv, "tiff", "TIFF"},
    {"MM\0*"sv, "tiff", "TIFF"},
    {"II+\0"sv, "tiff", "TIFF"},  // BigTIFF
    {"MM\0+"sv, "tiff", "TIFF"},
    {"v/1\x01"sv, "openexr", "OpenEXR"},
    // Recognised only to be refused by name.
    {"GIF8"sv, nullptr, "GIF"},
    {"BM"sv, nullptr, "BMP"},
    {"#?RADIANCE"sv, nullptr, "Radiance HDR"},
    {"#?RGBE"sv, nullptr, "Radiance HDR"},
    {"8BPS"sv, nullptr, "Photoshop PSD"},
    {"DDS "sv, nullptr, "DDS"},
    {"\0\0\0\x0cjP  "sv, nullptr, "JPEG 2000"},
    {"\xff\x4f\xff\x51"sv, nullptr, "JPEG 2000"},
    {"SDPX"sv, nullptr, "DPX"},
    {"XPDS"sv, nullptr, "DPX"},
    {"\x80\x2a\x5f\xd7"sv, nullptr, "Cineon"},
    {"\x01\xda"sv, nullptr, "SGI"},
    {"\x59\xa6\x6a\x95"sv, nullptr, "Sun raster"},
    {"gimp xcf"sv, nullptr, "GIMP XCF"},
    {"%PDF"sv, nullptr, "PDF"},
    {"<?xml"sv, nullptr, "XML (SVG?)"},
    {"<svg"sv, nullptr, "SVG"},
};

constexpr const char* kSupported = "chiaro reads PNG, JPEG, TIFF and OpenEXR";

std::string input_error(const std::string& path, const std::string& why) {
  return "cannot read image '" + path + "': " + why;
}

// The OpenImageIO plugin for the file's format, from its first bytes; refuses the others.
const char* sniff_format(const std::string& path) {
  char head[16] = {};
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw Error(input_error(path, "cannot open the file"), ErrorKind::Io);
  const std::size_t n = std::fread(head, 1, sizeof head, f);
  std::fclose(f);
  const std::string_view bytes(head, n);
  for (const Signature& s : kSignatures) {
    if (bytes.substr(0, s.magic.size()) != s.magic) continue;
    if (s.plugin) return s.plugin;
    throw Error(input_error(path, std::string("unsupported format ") + s.name + " (" + kSupported + ")"));
  }
  if (bytes.size() >= 12 && bytes.substr(0, 4) == "RIFF" && bytes.substr(8, 4) == "WEBP") {
    throw Error(input_error(path, std::string("unsupported format WebP (") + kSupported + ")"));
  }
  throw Error(input_error(path, std::string("not a PNG, JPEG, TIFF or OpenEXR file (") + kSupported +
                                    "; the format is told by the file's content, not its extension)"));
}

// Opens `path` with the plugin of its format and checks the declared size before anything
// is allocated for the pixels: a header may claim any size (a 60000x60000 PNG is 69 bytes).
std::unique_ptr<OIIO::ImageInput> open_checked(const std::string& path, ImageHeader& header) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(input_error(path, "no such file"));
  if (std::filesystem::is_directory(path, ec)) throw Error(input_error(path, "is a directory"));
  if (std::filesystem::file_size(path, ec) == 0) throw Error(input_error(path, "file is empty"));
  const char* plugin = sniff_format(path);
  auto in = OIIO::ImageInput::create(plugin);
  if (!in) throw Error(input_error(path, std::string("no ") + plugin + " reader: " + one_line(OIIO::geterror())));
  OIIO::ImageSpec spec;
  if (!in->open(path, spec)) {
    const std::string why = one_line(in->geterror());
    throw Error(input_error(path, why.empty() ? std::string("not a valid ") + plugin + " file" : why));
  }
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) throw Error(input_error(path, "zero-size image"));
  const auto pixels = std::int64_t(spec.width) * spec.height;
  if (pixels > kMaxImagePixels || spec.depth > 1) {
    throw Error(input_error(path, "declares " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                                      (spec.depth > 1 ? "x" + std::to_string(spec.depth) : std::string()) +
                                      " pixels, more than the " + std::to_string(kMaxImagePixels) +
                                      " (2^28) chiaro reads"));
  }
  if (spec.nchannels > kMaxImageChannels) {
    throw Error(input_error(path, "declares " + std::to_string(spec.nchannels) + " channels, more than the " +
                                      std::to_string(kMaxImageChannels) + " chiaro reads"));
  }
  if (spec.deep) throw Error(input_error(path, "deep images are not supported"));
  header.format = plugin;
  header.width = spec.width;
  header.height = spec.height;
  header.channels = spec.nchannels;
  header.is_float = spec.format.is_floating_point();
  header.channel_names.assign(spec.channelnames.begin(), spec.channelnames.end());
  const float t = spec.get_float_attribute("ExposureTime", 0.0f);
  header.exposure_time = std::isfinite(t) && t > 0.0f ? double(t) : 0.0;
  return in;
}

}  // namespace

ImageHeader read_image_header(const std::string& path) {
  SilenceStderr quiet;
  ImageHeader header;
  auto in = open_checked(path, header);
  in->close();
  return header;
}

Image read_image(const std::string& path) {
  SilenceStderr quiet;
  ImageHeader header;
  auto in = open_checked(path, header);
  Image img(header.width, header.height, header.channels);
  const bool ok = in->read_image(0, 0, 0, header.channels, OIIO::TypeDesc::FLOAT, img.pixels.data());
  // A decoder's warning is an error too: libjpeg reports a truncated or corrupt stream as a
  // warning and fills the missing rows with grey, which read_image calls a success.
  if (!ok || in->has_error()) {
    const std::string why = one_line(in->geterror());
    throw Error(input_error(path, why.empty() ? "cannot decode the pixels" : why));
  }
  img.channel_names = std::move(header.channel_names);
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
