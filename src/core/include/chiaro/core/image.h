// chiaro — images in memory and on disk (through OpenImageIO, which is loaded on the first
// read, write or resize: see image_module.h; a missing module is a chiaro::Error (Io)).
//
// Conventions: origin at the top-left pixel, x to the right, y down; pixels are stored
// row-major, channels interleaved, as 32-bit floats. Values are whatever the file holds
// after OpenImageIO's conversion to float: 8/16-bit files map to [0,1] without any
// colour-space conversion; EXR values are linear and may exceed 1.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace chiaro {
class ExecutionContext;
}

namespace chiaro {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<float> pixels;  ///< width * height * channels values
  /// Optional channel names ("beauty.R", "N.X", "Z", ...): OpenEXR keeps them as layers.
  /// Empty = the format's default names (R, G, B, A).
  std::vector<std::string> channel_names;

  Image() = default;
  Image(int w, int h, int c, float fill = 0.0f)
      : width(w), height(h), channels(c), pixels(std::size_t(w) * h * c, fill) {}

  bool empty() const { return pixels.empty(); }
  float& at(int x, int y, int c = 0) { return pixels[(std::size_t(y) * width + x) * channels + c]; }
  float at(int x, int y, int c = 0) const {
    return pixels[(std::size_t(y) * width + x) * channels + c];
  }
};

/// The extension of `path`, lower-cased, with its dot (".exr"; "" if none).
std::string lower_extension(const std::string& path);

/// The index of the channel named `name`, or -1.
int channel_index(const Image& image, const std::string& name);

/// The largest image chiaro reads: 2^28 pixels (16384 x 16384; 1 GiB per float channel),
/// and at most 64 channels. Checked from the header, before the pixels are allocated.
inline constexpr std::int64_t kMaxImagePixels = std::int64_t(1) << 28;
inline constexpr int kMaxImageChannels = 64;

/// What an image file's header declares (read without decoding the pixels).
struct ImageHeader {
  std::string format;  ///< OpenImageIO's format name: "png", "jpeg", "tiff" or "openexr"
  int width = 0, height = 0, channels = 0;
  /// True for floating-point pixel data (OpenEXR, float TIFF): linear light.
  bool is_float = false;
  std::vector<std::string> channel_names;
  /// OpenImageIO's "ExposureTime" attribute (EXIF, or OpenEXR's expTime) in seconds; 0 if
  /// absent or not positive.
  double exposure_time = 0.0;
};

/// Reads the header of a PNG, JPEG, TIFF or OpenEXR file. The format is told by the file's
/// first bytes, not its extension, and the file is opened with that format's reader only;
/// other formats are refused by name. Throws chiaro::Error (Input) naming the path if the
/// file is missing, empty, of another format, unreadable, or declares more than
/// kMaxImagePixels pixels or kMaxImageChannels channels (or a deep or volume image).
/// See docs/formats.md.
ImageHeader read_image_header(const std::string& path);

/// Reads an image (PNG, JPEG, TIFF or OpenEXR, checked as read_image_header does), with
/// its channel names. Throws chiaro::Error (Input) naming the path also if the pixel data
/// is truncated or corrupt, including what a decoder only warns about (libjpeg fills a
/// truncated JPEG with grey).
Image read_image(const std::string& path);

/// Output encoding for write_image.
enum class PixelDepth { Auto, UInt8, UInt16, Float };

/// Writes an image; the format follows the extension (.png, .exr, .tif, .jpg). PNG is
/// 8-bit unless `depth` is UInt16; EXR is always float (half is not used). Values are
/// clamped to [0,1] for integer formats. Channel names are written when set (all formats
/// accept them; OpenEXR keeps "layer.channel" names as layers). No time stamp is written,
/// so the same image is the same bytes. The write is atomic: a temporary file in the
/// same folder is renamed over `path`, so a failure never leaves a partial file.
void write_image(const std::string& path, const Image& image, PixelDepth depth = PixelDepth::Auto);

/// Whether write_image writes `path` at `depth` as float samples: OpenEXR always, TIFF
/// with depth Float (false for every other extension, supported or not). Float files hold
/// linear light, 8/16-bit files sRGB-encoded values (as ImageHeader::is_float on reading).
bool writes_float_samples(const std::string& path, PixelDepth depth);

/// write_image that also records `seconds` (if > 0) as the ExposureTime attribute (EXIF
/// where the format has it, OpenEXR's expTime), as a camera or a renderer would.
void write_image_with_exposure(const std::string& path, const Image& image, double seconds,
                               PixelDepth depth = PixelDepth::Auto);

/// Resamples with a filter (OpenImageIO's resize, a Blackman–Harris filter sized to the
/// scale factor, i.e. properly low-passed when minifying).
/// Throws chiaro::Error (Input) unless width and height are at least 1 and width x height
/// is at most kMaxImagePixels (what the readers take).
/// With `context`, bands of rows are resized on its pool: the same bytes for any thread
/// count (each output pixel depends on its position alone).
Image resize_image(const Image& image, int width, int height, ExecutionContext* context = nullptr);

}  // namespace chiaro
