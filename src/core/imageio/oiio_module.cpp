// libchiaro_imageio.so: the Backend of backend.h on OpenImageIO. The only code of chiaro
// that includes OpenImageIO; loaded by core on first use (image_module.cpp).
//
// Every error is taken through OpenImageIO's error API (ImageInput/ImageOutput::geterror,
// OIIO::geterror for create()), and always retrieved, so OpenImageIO has no pending message
// to print by itself (it reports unretrieved errors on stderr).
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "backend.h"

namespace chiaro::imageio {
namespace {

OIIO::TypeDesc to_oiio(SampleType t) {
  switch (t) {
    case SampleType::UInt8: return OIIO::TypeDesc::UINT8;
    case SampleType::UInt16: return OIIO::TypeDesc::UINT16;
    case SampleType::Half: return OIIO::TypeDesc::HALF;
    case SampleType::Float: return OIIO::TypeDesc::FLOAT;
  }
  return OIIO::TypeDesc::UINT8;
}

// The message of an object's pending errors, or `fallback` when it has none.
template <typename T>
std::string take_error(T& object, const char* fallback) {
  std::string e = object.geterror();
  return e.empty() ? std::string(fallback) : e;
}

std::string take_global_error(const char* fallback) {
  std::string e = OIIO::geterror();
  return e.empty() ? std::string(fallback) : e;
}

class OiioReader final : public Reader {
 public:
  explicit OiioReader(std::unique_ptr<OIIO::ImageInput> in, int channels) : in_(std::move(in)), channels_(channels) {}
  ~OiioReader() override {
    in_->close();
    in_->geterror();  // nothing left for OpenImageIO to report by itself
  }

  bool read_float(float* pixels, std::string& error) override {
    const bool ok = in_->read_image(0, 0, 0, channels_, OIIO::TypeDesc::FLOAT, pixels);
    // A decoder's warning is an error too: libjpeg reports a truncated or corrupt stream as
    // a warning and fills the missing rows with grey, which read_image calls a success.
    if (ok && !in_->has_error()) return true;
    error = take_error(*in_, "");
    return false;
  }

 private:
  std::unique_ptr<OIIO::ImageInput> in_;
  int channels_;
};

class OiioBackend final : public Backend {
 public:
  const char* chiaro_version() const override { return CHIARO_VERSION; }

  void run_on_calling_thread() override {
    OIIO::attribute("threads", 1);       // OpenImageIO's own pool
    OIIO::attribute("exr_threads", -1);  // OpenEXR's global pool (Imf::setGlobalThreadCount(0))
  }

  std::string library_version() const override { return std::string("OpenImageIO ") + OIIO_VERSION_STRING; }

  std::unique_ptr<Reader> open(const std::string& path, const char* format, HeaderInfo& header,
                               std::string& error) override {
    auto in = OIIO::ImageInput::create(format);
    if (!in) {
      error = take_global_error("no reader for this format");
      return nullptr;
    }
    OIIO::ImageSpec spec;
    if (!in->open(path, spec)) {
      error = take_error(*in, "");
      return nullptr;
    }
    header.width = spec.width;
    header.height = spec.height;
    header.depth = spec.depth;
    header.channels = spec.nchannels;
    header.is_float = spec.format.is_floating_point();
    header.deep = spec.deep;
    header.channel_names.assign(spec.channelnames.begin(), spec.channelnames.end());
    header.exposure_time = double(spec.get_float_attribute("ExposureTime", 0.0f));
    const int channels = spec.nchannels;
    return std::make_unique<OiioReader>(std::move(in), channels);
  }

  bool write(const std::string& path, const WriteSpec& w, const float* pixels, const std::function<bool()>& keep_going,
             std::string& error) override {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
      error = take_global_error("no writer for this extension");
      return false;
    }
    OIIO::ImageSpec spec(w.width, w.height, w.channels, to_oiio(w.type));
    for (SampleType t : w.channel_types) spec.channelformats.push_back(to_oiio(t));
    if (!w.channel_names.empty()) {
      spec.channelnames.assign(w.channel_names.begin(), w.channel_names.end());
      spec.alpha_channel = w.alpha_channel;
      spec.z_channel = w.z_channel;
    }
    if (w.zip_compression) spec.attribute("compression", "zip");
    if (w.clear_date_time) spec.attribute("DateTime", "");
    if (w.png_compression_level >= 0) spec.attribute("png:compressionLevel", w.png_compression_level);
    if (w.exposure_time > 0.0) spec.attribute("ExposureTime", float(w.exposure_time));
    // Integer formats: OpenImageIO clamps the float -> integer conversion to [0,1].
    bool stopped = false;
    int next_row = 0;
    const bool ok = out->open(path, spec) && write_strips(*out, w, pixels, keep_going, stopped, next_row);
    if (stopped && std::string(out->format_name()) == "png") give_libpng_an_idat(*out, w, next_row);
    const bool closed = out->close();
    if (stopped) {
      out->geterror();  // nothing left for OpenImageIO to report by itself
      error.clear();
      return false;
    }
    if (ok && closed) return true;
    error = take_error(*out, "the image library reported no reason");
    return false;
  }

  // A PNG stopped before its first IDAT chunk makes libpng print "libpng error: No IDATs
  // written into file" on stderr when OpenImageIO closes it. The file is removed anyway:
  // a few rows of incompressible noise (more than libpng's 8-KiB compression buffer) give
  // it one (or the last row does, finishing the stream), so a Ctrl-C is silent. `y`: the
  // next row to write. Errors are ignored (the write is being abandoned).
  static void give_libpng_an_idat(OIIO::ImageOutput& out, const WriteSpec& w, int y) {
    const OIIO::ImageSpec& spec = out.spec();
    const std::size_t row_bytes = std::max<std::size_t>(1, spec.scanline_bytes(true));
    const int rows = int(std::min<std::size_t>(std::size_t(w.height - y), 2 * 8192 / row_bytes + 2));
    if (rows <= 0) return;
    std::vector<float> noise(std::size_t(rows) * std::size_t(w.width) * std::size_t(w.channels));
    std::uint32_t state = 12345u;
    for (float& v : noise) {
      state = state * 1664525u + 1013904223u;
      v = float(state >> 8) / 16777216.0f;
    }
    out.write_scanlines(spec.y + y, spec.y + y + rows, spec.z, OIIO::TypeDesc::FLOAT, noise.data());
    out.geterror();
  }

  // The rows in strips, as ImageOutput::write_image writes them in chunks (each a multiple
  // of a TIFF's rows per strip, so a TIFF takes the same path and gets the same strips; PNG
  // and OpenEXR encode row by row, so the split does not change their bytes either), with
  // keep_going asked before each strip. `stopped`: keep_going said no, before row `y`.
  static bool write_strips(OIIO::ImageOutput& out, const WriteSpec& w, const float* pixels,
                           const std::function<bool()>& keep_going, bool& stopped, int& y) {
    const OIIO::ImageSpec& spec = out.spec();
    const int rps = std::max(1, spec.get_int_attribute("tiff:RowsPerStrip", 64));
    const int strip = (kWriteStripRows + rps - 1) / rps * rps;
    const std::size_t row_floats = std::size_t(w.width) * std::size_t(w.channels);
    for (y = 0; y < w.height; y += strip) {
      if (keep_going && !keep_going()) {
        stopped = true;
        return false;
      }
      const int end = std::min(y + strip, w.height);
      if (!out.write_scanlines(spec.y + y, spec.y + end, spec.z, OIIO::TypeDesc::FLOAT, pixels + std::size_t(y) * row_floats)) {
        return false;
      }
    }
    return true;
  }

  bool resize(const float* src, int w, int h, int channels, float* dst, int dst_w, int dst_h, int y0, int y1,
              std::string& error) override {
    const OIIO::ImageSpec src_spec(w, h, channels, OIIO::TypeDesc::FLOAT);
    // ImageBuf wraps the caller's buffer without copying; resize only reads it.
    const OIIO::ImageBuf in(src_spec, const_cast<float*>(src));
    const OIIO::ImageSpec dst_spec(dst_w, dst_h, channels, OIIO::TypeDesc::FLOAT);
    OIIO::ImageBuf out(dst_spec, dst);
    // nthreads = 1: no threads behind the caller's back (core runs row bands on its pool).
    // The filter and the scale come from the whole images' specs; the ROI bounds the rows.
    const OIIO::ROI rows(0, dst_w, y0, y1, 0, 1, 0, channels);
    if (!OIIO::ImageBufAlgo::resize(out, in, "blackman-harris", 0.0f, rows, 1)) {
      error = take_error(out, "resize failed");
      return false;
    }
    return true;
  }
};

}  // namespace
}  // namespace chiaro::imageio

extern "C" __attribute__((visibility("default"))) chiaro::imageio::Backend* chiaro_imageio_backend_v1(int abi) {
  if (abi != chiaro::imageio::kAbiVersion) return nullptr;
  static chiaro::imageio::OiioBackend backend;
  return &backend;
}
