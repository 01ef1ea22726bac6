#include "chiaro/core/image.h"
#include "chiaro/core/image_grey8.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <string_view>

#include <zlib.h>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/context.h"
#include "chiaro/core/error.h"
#include "chiaro/core/exr.h"
#include "chiaro/core/huge_pages.h"
#include "chiaro/core/image_write.h"
#include "chiaro/core/quiet.h"
#include "image_backend.h"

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

// PNG: every chunk complete, with the right CRC, up to IEND. Through OpenImageIO 2.4's PNG
// reader, libpng prints "libpng error: ..." on stderr by itself for a truncated or corrupt
// file (OpenImageIO's error handler records the message and returns, and libpng then calls
// its default handler, which prints); this check refuses those files before libpng sees
// them. What remains is a file crafted with right CRCs around bad compressed data.
void check_png_chunks(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw Error(input_error(path, "cannot open the file"), ErrorKind::Io);
  std::fseek(f.get(), 8, SEEK_SET);  // the signature, checked by sniff_format
  std::vector<unsigned char> block(std::size_t(1) << 16);
  for (;;) {
    unsigned char head[8];
    const std::size_t got = std::fread(head, 1, 8, f.get());
    if (got == 0) throw Error(input_error(path, "truncated PNG file (no IEND chunk)"));
    if (got < 8) throw Error(input_error(path, "truncated PNG file (cut inside a chunk header)"));
    const std::uint32_t length = std::uint32_t(head[0]) << 24 | std::uint32_t(head[1]) << 16 |
                                 std::uint32_t(head[2]) << 8 | std::uint32_t(head[3]);
    std::string type(reinterpret_cast<const char*>(head + 4), 4);
    for (char& c : type) {
      if (!std::isalpha(static_cast<unsigned char>(c))) c = '?';
    }
    if (length > 0x7fffffffu) throw Error(input_error(path, "corrupt PNG file (chunk '" + type + "' length)"));
    uLong crc = crc32(0L, head + 4, 4);
    for (std::uint32_t left = length; left > 0;) {
      const std::size_t want = std::min<std::size_t>(left, block.size());
      const std::size_t n = std::fread(block.data(), 1, want, f.get());
      crc = crc32(crc, block.data(), uInt(n));
      if (n < want) throw Error(input_error(path, "truncated PNG file (chunk '" + type + "' is cut short)"));
      left -= std::uint32_t(n);
    }
    unsigned char stored[4];
    if (std::fread(stored, 1, 4, f.get()) < 4) {
      throw Error(input_error(path, "truncated PNG file (chunk '" + type + "' is cut short)"));
    }
    const uLong want = uLong(stored[0]) << 24 | uLong(stored[1]) << 16 | uLong(stored[2]) << 8 | uLong(stored[3]);
    if (crc != want) throw Error(input_error(path, "corrupt PNG file (chunk '" + type + "' fails its CRC check)"));
    if (type == "IEND") return;
  }
}

// Opens `path` with the plugin of its format and checks the declared size before anything
// is allocated for the pixels: a header may claim any size (a 60000x60000 PNG is 69 bytes).
std::unique_ptr<imageio::Reader> open_checked(const std::string& path, ImageHeader& header, bool* is_uint8 = nullptr) {
  std::error_code ec;
  require_regular_file(path, "image");
  if (std::filesystem::file_size(path, ec) == 0) throw Error(input_error(path, "file is empty"));
  const char* plugin = sniff_format(path);
  if (std::string_view(plugin) == "png") check_png_chunks(path);
  imageio::HeaderInfo spec;
  std::string why;
  auto in = image_backend().open(path, plugin, spec, why);
  if (!in) {
    why = one_line(why);
    throw Error(input_error(path, why.empty() ? std::string("not a valid ") + plugin + " file" : why));
  }
  if (spec.width <= 0 || spec.height <= 0 || spec.channels <= 0) throw Error(input_error(path, "zero-size image"));
  const auto pixels = std::int64_t(spec.width) * spec.height;
  if (pixels > kMaxImagePixels || spec.depth > 1) {
    throw Error(input_error(path, "declares " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                                      (spec.depth > 1 ? "x" + std::to_string(spec.depth) : std::string()) +
                                      " pixels, more than the " + std::to_string(kMaxImagePixels) +
                                      " (2^28) chiaro reads"));
  }
  if (spec.channels > kMaxImageChannels) {
    throw Error(input_error(path, "declares " + std::to_string(spec.channels) + " channels, more than the " +
                                      std::to_string(kMaxImageChannels) + " chiaro reads"));
  }
  if (spec.deep) throw Error(input_error(path, "deep images are not supported"));
  header.format = plugin;
  header.width = spec.width;
  header.height = spec.height;
  header.channels = spec.channels;
  header.is_float = spec.is_float;
  if (is_uint8) *is_uint8 = spec.is_uint8;
  header.channel_names = std::move(spec.channel_names);
  const double t = spec.exposure_time;
  header.exposure_time = std::isfinite(t) && t > 0.0 ? t : 0.0;
  return in;
}

}  // namespace

ImageHeader read_image_header(const std::string& path) {
  ImageHeader header;
  open_checked(path, header);  // the reader is closed when the returned pointer goes
  return header;
}

namespace {

// `n` samples of 0 for a decoder to overwrite, a large buffer on huge pages (faulted in 2 MB
// at a time instead of 4 kB: for an 8192^2 mask's 256 MB of floats most of the read's time
// outside the decoder). Only the allocation differs.
template <typename T>
std::vector<T> pixel_buffer(std::size_t n) {
  std::vector<T> v;
  v.reserve(n);  // allocated, not yet touched
  advise_huge_pages(v.data(), n * sizeof(T));
  v.resize(n);
  return v;
}

}  // namespace

Image read_image(const std::string& path) {
  ImageHeader header;
  auto in = open_checked(path, header);
  Image img;
  img.width = header.width;
  img.height = header.height;
  img.channels = header.channels;
  img.pixels = pixel_buffer<float>(std::size_t(header.width) * std::size_t(header.height) * std::size_t(header.channels));
  // A decoder's warning is an error too (the module reports it): libjpeg reports a
  // truncated or corrupt stream as a warning and fills the missing rows with grey.
  std::string why;
  if (!in->read_float(img.pixels.data(), why)) {
    why = one_line(why);
    throw Error(input_error(path, why.empty() ? "cannot decode the pixels" : why));
  }
  img.channel_names = std::move(header.channel_names);
  return img;
}

bool read_grey8_png(const std::string& path, Grey8Image& out) {
  ImageHeader header;
  bool is_uint8 = false;
  auto in = open_checked(path, header, &is_uint8);
  if (header.format != "png" || header.channels != 1 || !is_uint8) return false;
  std::vector<unsigned char> pixels = pixel_buffer<unsigned char>(std::size_t(header.width) * std::size_t(header.height));
  std::string why;
  if (!in->read_uint8(pixels.data(), why)) {
    why = one_line(why);
    throw Error(input_error(path, why.empty() ? "cannot decode the pixels" : why));
  }
  out.width = header.width;
  out.height = header.height;
  out.pixels = std::move(pixels);
  return true;
}

namespace {

using imageio::SampleType;

// `encode(tmp, spec, keep_going, why)`: the backend's write of the pixels into tmp.
using Encode = std::function<bool(const std::string& tmp, const imageio::WriteSpec& spec,
                                  const std::function<bool()>& keep_going, std::string& why)>;
constexpr int kPngFilterNone = 0x08;  // libpng's PNG_FILTER_NONE (png.h is not included here)

void write_encoded(const std::string& path, const Image& image, SampleType type,
                   const std::vector<SampleType>& channel_types, double exposure_time, const Job& job,
                   const Encode& encode);

void write_typed(const std::string& path, const Image& image, SampleType type,
                 const std::vector<SampleType>& channel_types, double exposure_time, const Job& job) {
  write_encoded(path, image, type, channel_types, exposure_time, job,
                [&](const std::string& tmp, const imageio::WriteSpec& spec, const std::function<bool()>& keep_going,
                    std::string& why) {
                  return image_backend().write(tmp, spec, image.pixels.data(), keep_going, why);
                });
}

// write_image, write_exr, write_image_with_exposure and write_image_rows8: `type` for every
// channel, or `channel_types` (one per channel) for OpenEXR; `image`: its size, channels and
// names (its pixels are encode's).
void write_encoded(const std::string& path, const Image& image, SampleType type,
                   const std::vector<SampleType>& channel_types, double exposure_time, const Job& job,
                   const Encode& encode) {
  const std::string ext = lower_extension(path);
  imageio::WriteSpec spec;
  spec.width = image.width;
  spec.height = image.height;
  spec.channels = image.channels;
  spec.type = type;
  spec.channel_types = channel_types;
  if (!image.channel_names.empty()) {
    if (int(image.channel_names.size()) != image.channels) {
      throw Error("cannot write image '" + path + "': " + std::to_string(image.channel_names.size()) +
                  " channel names for " + std::to_string(image.channels) + " channels");
    }
    spec.channel_names = image.channel_names;
    for (int c = 0; c < image.channels; ++c) {
      if (image.channel_names[c] == "A") spec.alpha_channel = c;
      if (image.channel_names[c] == "Z") spec.z_channel = c;
    }
  }
  spec.zip_compression = ext == ".exr" || type == SampleType::Float;
  // No time stamp (OpenEXR's capDate, TIFF's DateTime): the same content is the same bytes.
  spec.clear_date_time = ext == ".exr" || ext == ".tif" || ext == ".tiff";
  // zlib level 1: several times faster than the default 6 for ~10% larger masks
  // (an animation writes a frame every few tens of milliseconds).
  if (ext == ".png") spec.png_compression_level = 1;
  // A grey PNG is a data image (a mask, a weight, a guide): its rows are stored unfiltered
  // (libpng's PNG_FILTER_NONE). libpng's adaptive choice tries five filters on every row:
  // on an 8192^2 mask ~0.2 s of the write, and of every read's unfiltering, for files ~2%
  // smaller (masks are mostly flat). Colour images keep the adaptive filters.
  if (ext == ".png" && image.channels == 1) spec.png_filter = kPngFilterNone;
  spec.exposure_time = exposure_time;
  // Asked before each strip of rows: the module throws nothing, so what check_in throws
  // (the interruption, or the poll's own exception) waits here and is rethrown after it.
  std::exception_ptr stop;
  std::function<bool()> keep_going;
  if (job.cancel != nullptr || job.poll) {
    keep_going = [&]() noexcept {
      try {
        job.check_in("write image '" + path + "'");
        return true;
      } catch (...) {
        stop = std::current_exception();
        return false;
      }
    };
  }
  write_atomically(path, [&](const std::string& tmp) {
    std::string why;
    if (!encode(tmp, spec, keep_going, why)) {
      if (stop) std::rethrow_exception(stop);  // write_atomically removes tmp
      throw Error("cannot write image '" + path + "': " + one_line(why), ErrorKind::Io);
    }
  });
}

SampleType file_type(const std::string& path, PixelDepth depth) {
  const std::string ext = lower_extension(path);
  if (writes_float_samples(path, depth)) return SampleType::Float;
  if (ext == ".png" || ext == ".tif" || ext == ".tiff") {
    return depth == PixelDepth::UInt16 ? SampleType::UInt16 : SampleType::UInt8;
  }
  if (ext == ".jpg" || ext == ".jpeg") return SampleType::UInt8;
  throw Error("cannot write image '" + path + "': unsupported extension '" + ext +
              "' (use .png, .exr, .tif or .jpg)");
}

}  // namespace

bool writes_float_samples(const std::string& path, PixelDepth depth) {
  const std::string ext = lower_extension(path);
  return ext == ".exr" || (depth == PixelDepth::Float && (ext == ".tif" || ext == ".tiff"));
}

void write_image(const std::string& path, const Image& image, PixelDepth depth) { write_image(path, image, depth, Job{}); }

void write_image(const std::string& path, const Image& image, PixelDepth depth, const Job& job) {
  if (image.empty()) throw Error("cannot write image '" + path + "': image is empty");
  write_typed(path, image, file_type(path, depth), {}, 0.0, job);
}

void write_image_rows8(const std::string& path, int width, int height, int channels, const Rows8& rows,
                       const Job& job) {
  if (width < 1 || height < 1 || channels < 1) throw Error("cannot write image '" + path + "': image is empty");
  const SampleType type = file_type(path, PixelDepth::UInt8);
  if (type != SampleType::UInt8) {
    throw Error("cannot write image '" + path + "' from 8-bit rows: use a .png or .tif file");
  }
  Image shape;  // the size and channels only: no pixels
  shape.width = width;
  shape.height = height;
  shape.channels = channels;
  write_encoded(path, shape, type, {}, 0.0, job,
                [&](const std::string& tmp, const imageio::WriteSpec& spec, const std::function<bool()>& keep_going,
                    std::string& why) {
                  return image_backend().write_rows8(tmp, spec, rows, keep_going, why);
                });
}

void write_image_with_exposure(const std::string& path, const Image& image, double seconds, PixelDepth depth) {
  write_image_with_exposure(path, image, seconds, depth, Job{});
}

void write_image_with_exposure(const std::string& path, const Image& image, double seconds, PixelDepth depth,
                               const Job& job) {
  if (image.empty()) throw Error("cannot write image '" + path + "': image is empty");
  write_typed(path, image, file_type(path, depth), {}, seconds, job);
}

void write_exr(const std::string& path, const Image& image, const std::vector<bool>& half) {
  write_exr(path, image, half, Job{});
}

void write_exr(const std::string& path, const Image& image, const std::vector<bool>& half, const Job& job) {
  if (image.empty()) throw Error("cannot write image '" + path + "': image is empty");
  if (lower_extension(path) != ".exr") throw Error("cannot write image '" + path + "': expected a .exr file");
  if (int(half.size()) != image.channels) {
    throw Error("cannot write image '" + path + "': " + std::to_string(half.size()) + " channel types for " +
                std::to_string(image.channels) + " channels");
  }
  std::vector<SampleType> types;
  bool any_float = false;
  for (bool h : half) {
    types.push_back(h ? SampleType::Half : SampleType::Float);
    any_float = any_float || !h;
  }
  // The widest channel type for the file, as OpenImageIO expects with per-channel types.
  write_typed(path, image, any_float ? SampleType::Float : SampleType::Half, types, 0.0, job);
}

namespace {

// resize_image's and resize_image_into's bounds on the new size.
void check_resize_size(int width, int height) {
  if (width < 1 || height < 1 || std::int64_t(width) * height > kMaxImagePixels) {
    throw Error("resize to " + std::to_string(width) + "x" + std::to_string(height) +
                ": width and height must be at least 1, and width x height at most " +
                std::to_string(kMaxImagePixels) + " (2^28) pixels");
  }
}

}  // namespace

Image resize_image(const Image& image, int width, int height, ExecutionContext* context) {
  check_resize_size(width, height);
  if (image.width == width && image.height == height) return image;
  Image out(width, height, image.channels);
  resize_image_into(image, out, context);
  return out;
}

void resize_image_into(const Image& image, Image& out, ExecutionContext* context) {
  const int width = out.width, height = out.height;
  check_resize_size(width, height);
  if (out.channels != image.channels ||
      out.pixels.size() != std::size_t(width) * std::size_t(height) * std::size_t(out.channels)) {
    throw Error("resize_image_into: the output is not a " + std::to_string(width) + "x" + std::to_string(height) + "x" +
                std::to_string(image.channels) + " image");
  }
  if (image.width == width && image.height == height) {
    out.pixels = image.pixels;
    return;
  }
  imageio::Backend& backend = image_backend();
  // Bands of a fixed height (not per thread): the split, like each pixel, is the same for
  // any thread count.
  constexpr int kBand = 64;
  const int bands = (height + kBand - 1) / kBand;
  std::vector<std::string> why(static_cast<std::size_t>(bands));
  std::vector<char> ok(static_cast<std::size_t>(bands), 0);
  auto band = [&](std::size_t b, int) {
    const int y0 = int(b) * kBand, y1 = std::min(height, y0 + kBand);
    ok[b] = backend.resize(image.pixels.data(), image.width, image.height, image.channels, out.pixels.data(), width,
                           height, y0, y1, why[b]);
  };
  if (context != nullptr && context->threads() > 1 && bands > 1) {
    context->pool().parallel_for(std::size_t(bands), band);
  } else {
    for (std::size_t b = 0; b < std::size_t(bands); ++b) band(b, 0);
  }
  for (std::size_t b = 0; b < std::size_t(bands); ++b) {
    if (!ok[b]) throw Error("image resize failed: " + one_line(why[b]));
  }
}

}  // namespace chiaro
