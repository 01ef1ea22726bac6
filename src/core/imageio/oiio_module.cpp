// libchiaro_imageio.so: the Backend of backend.h on OpenImageIO. The only code of chiaro
// that includes OpenImageIO; loaded by core on first use (image_module.cpp).
//
// Every error is taken through OpenImageIO's error API (ImageInput/ImageOutput::geterror,
// OIIO::geterror for create()), and always retrieved, so OpenImageIO has no pending message
// to print by itself (it reports unretrieved errors on stderr).
#include <OpenImageIO/filter.h>
#include <OpenImageIO/fmath.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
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

// The resize's filter, as ImageBufAlgo::resize makes it for a filter name and width 0: the
// filter's own width, times the scale factor where it enlarges.
std::shared_ptr<OIIO::Filter2D> resize_filter(const char* name, float wratio, float hratio) {
  for (int i = 0, e = OIIO::Filter2D::num_filters(); i < e; ++i) {
    OIIO::FilterDesc fd;
    OIIO::Filter2D::get_filterdesc(i, &fd);
    if (std::string(fd.name) == name) {
      return std::shared_ptr<OIIO::Filter2D>(
          OIIO::Filter2D::create(name, fd.width * std::max(1.0f, wratio), fd.width * std::max(1.0f, hratio)),
          OIIO::Filter2D::destroy);
    }
  }
  return nullptr;
}

// The tap weights of one output column (or row) along one axis: ImageBufAlgo::resize's
// arithmetic (OpenImageIO 2.4, separable filters), operation for operation, so that every
// weight has its bits. `first` is the first source index under the filter (unclamped).
struct Taps {
  int first = 0;
  bool any = false;  // the normalised weights sum to non-zero (else the pixel is 0)
};

Taps axis_taps(const OIIO::Filter2D& filter, bool x_axis, int d, int src_n, int dst_n, int rad, float* weights) {
  const float ratio = float(dst_n) / float(src_n);
  const float pixel = 1.0f / float(dst_n);
  const float s = (float(d) - 0.0f + 0.5f) * pixel;
  const float f = 0.0f + s * float(src_n);
  int i0 = 0;
  const float frac = OIIO::floorfrac(f, &i0);
  const int taps = 2 * rad + 1;
  float total = 0.0f;
  for (int i = 0; i < taps; ++i) {
    const float at = ratio * (float(i - rad) - (frac - 0.5f));
    const float w = x_axis ? filter.xfilt(at) : filter.yfilt(at);
    weights[i] = w;
    total += w;
  }
  if (total != 0.0f) {
    for (int i = 0; i < taps; ++i) weights[i] /= total;
  }
  Taps t;
  t.first = OIIO::ifloor(f) - rad;
  float again = 0.0f;  // resize_ sums the normalised x weights again for its test
  for (int i = 0; i < taps; ++i) again += weights[i];
  t.any = x_axis ? again != 0.0f : total != 0.0f;
  return t;
}

// Rows [y0, y1) of ImageBufAlgo::resize(dst, src, filter) (clamped edges), with the same
// bytes: each pixel sums w_y[j] * w_x[i] * src over the taps in resize_'s order (rows, then
// columns, skipping zero weights) in float, but over a whole output row at a time, from
// source rows spread out once per tap column (`spread`), so that the loops vectorise.
void resize_separable(const OIIO::Filter2D& filter, const float* src, int w, int h, int channels, float* dst, int dst_w,
                      int dst_h, int y0, int y1) {
  const float filterrad = filter.width() / 2.0f;
  const int radi = int(std::ceil(filterrad / (float(dst_w) / float(w))));
  const int radj = int(std::ceil(filterrad / (float(dst_h) / float(h))));
  const int xtaps = 2 * radi + 1, ytaps = 2 * radj + 1;
  const std::size_t C = std::size_t(channels), row = std::size_t(dst_w) * C;
  // The x weights of every column, spread to its channels: wx[i * row + x * C + c].
  std::vector<float> wx(std::size_t(xtaps) * row), weights(std::size_t(std::max(xtaps, ytaps)));
  std::vector<int> first(static_cast<std::size_t>(dst_w));
  std::vector<char> any(static_cast<std::size_t>(dst_w));
  for (int x = 0; x < dst_w; ++x) {
    const Taps t = axis_taps(filter, true, x, w, dst_w, radi, weights.data());
    first[std::size_t(x)] = t.first;
    any[std::size_t(x)] = t.any;
    for (int i = 0; i < xtaps; ++i) {
      for (std::size_t c = 0; c < C; ++c) wx[std::size_t(i) * row + std::size_t(x) * C + c] = weights[std::size_t(i)];
    }
  }
  // spread[(u mod ytaps) * xtaps + i] holds source row u (clamped) at each output column's
  // tap i; `held` says which u each slot holds (rows move forward as the output rows do).
  std::vector<float> spread(std::size_t(ytaps) * std::size_t(xtaps) * row);
  std::vector<long> held(static_cast<std::size_t>(ytaps), std::numeric_limits<long>::min());
  std::vector<char> finite(static_cast<std::size_t>(ytaps));
  std::vector<float> pel(row), wy(static_cast<std::size_t>(ytaps));
  for (int y = y0; y < y1; ++y) {
    const Taps ty = axis_taps(filter, false, y, h, dst_h, radj, wy.data());
    for (int j = 0; j < ytaps; ++j) {  // the source rows under the filter, spread out
      const long u = long(ty.first) + j;
      const std::size_t slot = std::size_t(((u % ytaps) + ytaps) % ytaps);
      if (wy[std::size_t(j)] == 0.0f || held[slot] == u) continue;
      held[slot] = u;
      const float* line = src + std::size_t(std::clamp(u, 0L, long(h - 1))) * std::size_t(w) * C;
      finite[slot] = std::all_of(line, line + std::size_t(w) * C, [](float v) { return std::isfinite(v); });
      float* sp = spread.data() + slot * std::size_t(xtaps) * row;
      for (int i = 0; i < xtaps; ++i) {
        float* si = sp + std::size_t(i) * row;
        for (int x = 0; x < dst_w; ++x) {
          const float* p = line + std::size_t(std::clamp(first[std::size_t(x)] + i, 0, w - 1)) * C;
          for (std::size_t c = 0; c < C; ++c) si[std::size_t(x) * C + c] = p[c];
        }
      }
    }
    std::fill(pel.begin(), pel.end(), 0.0f);
    // In column chunks, so that a chunk's sums and rows stay in the cache over all taps.
    constexpr std::size_t kChunk = 512;
    for (std::size_t k0 = 0; k0 < row; k0 += kChunk) {
      const std::size_t k1 = std::min(row, k0 + kChunk);
      for (int j = 0; j < ytaps; ++j) {
        const float wj = wy[std::size_t(j)];
        if (wj == 0.0f) continue;
        const long u = long(ty.first) + j;
        const std::size_t slot = std::size_t(((u % ytaps) + ytaps) % ytaps);
        const float* sp = spread.data() + slot * std::size_t(xtaps) * row;
        for (int i = 0; i < xtaps; ++i) {
          const float* __restrict wi = wx.data() + std::size_t(i) * row;
          const float* __restrict si = sp + std::size_t(i) * row;
          float* __restrict acc = pel.data();
          if (finite[slot]) {
            // resize_ skips w == 0; adding w * s = +-0 instead is the same for a finite s
            // (x + +-0 = x, and the sum is never -0: it starts at +0).
            for (std::size_t k = k0; k < k1; ++k) acc[k] += (wj * wi[k]) * si[k];
          } else {
            for (std::size_t k = k0; k < k1; ++k) {
              const float wk = wj * wi[k];
              if (wk != 0.0f) acc[k] += wk * si[k];  // 0 * an infinite or NaN source is no tap
            }
          }
        }
      }
    }
    float* out = dst + std::size_t(y) * row;
    for (int x = 0; x < dst_w; ++x) {
      const bool keep = ty.any && any[std::size_t(x)];
      for (std::size_t c = 0; c < C; ++c) {
        const std::size_t k = std::size_t(x) * C + c;
        out[k] = keep ? pel[k] : 0.0f;
      }
    }
  }
}

// The filter of every resize (backend.h).
constexpr const char* kResizeFilter = "blackman-harris";

// resize_separable's spread rows hold ytaps x xtaps output rows; a large minification
// (thousands of taps) takes ImageBufAlgo::resize itself instead (the same bytes, slower).
constexpr std::size_t kMaxSpreadFloats = std::size_t(1) << 24;  // 64 MiB

std::size_t spread_floats(const OIIO::Filter2D& filter, int w, int h, int channels, int dst_w, int dst_h) {
  const float filterrad = filter.width() / 2.0f;
  const double xtaps = 2.0 * std::ceil(filterrad / (float(dst_w) / float(w))) + 1.0;
  const double ytaps = 2.0 * std::ceil(filterrad / (float(dst_h) / float(h))) + 1.0;
  const double n = xtaps * ytaps * double(dst_w) * double(channels);
  return n > double(kMaxSpreadFloats) ? kMaxSpreadFloats + 1 : std::size_t(n);
}

// Rows [y0, y1) through ImageBufAlgo::resize itself (what resize_separable reproduces).
bool library_resize(const float* src, int w, int h, int channels, float* dst, int dst_w, int dst_h, int y0, int y1,
                    std::string& error) {
  const OIIO::ImageSpec src_spec(w, h, channels, OIIO::TypeDesc::FLOAT);
  // ImageBuf wraps the caller's buffer without copying; resize only reads it.
  const OIIO::ImageBuf in(src_spec, const_cast<float*>(src));
  const OIIO::ImageSpec dst_spec(dst_w, dst_h, channels, OIIO::TypeDesc::FLOAT);
  OIIO::ImageBuf out(dst_spec, dst);
  // nthreads = 1: no threads behind the caller's back (core runs row bands on its pool).
  // The filter and the scale come from the whole images' specs; the ROI bounds the rows.
  const OIIO::ROI rows(0, dst_w, y0, y1, 0, 1, 0, channels);
  if (!OIIO::ImageBufAlgo::resize(out, in, kResizeFilter, 0.0f, rows, 1)) {
    error = take_error(out, "resize failed");
    return false;
  }
  return true;
}

class OiioReader final : public Reader {
 public:
  explicit OiioReader(std::unique_ptr<OIIO::ImageInput> in, int channels) : in_(std::move(in)), channels_(channels) {}
  ~OiioReader() override {
    in_->close();
    in_->geterror();  // nothing left for OpenImageIO to report by itself
  }

  bool read_float(float* pixels, std::string& error) override { return read(OIIO::TypeDesc::FLOAT, pixels, error); }
  bool read_uint8(unsigned char* pixels, std::string& error) override {
    return read(OIIO::TypeDesc::UINT8, pixels, error);
  }

 private:
  bool read(OIIO::TypeDesc type, void* pixels, std::string& error) {
    const bool ok = in_->read_image(0, 0, 0, channels_, type, pixels);
    // A decoder's warning is an error too: libjpeg reports a truncated or corrupt stream as
    // a warning and fills the missing rows with grey, which read_image calls a success.
    if (ok && !in_->has_error()) return true;
    error = take_error(*in_, "");
    return false;
  }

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
    header.is_uint8 = spec.format == OIIO::TypeDesc::UINT8 && spec.channelformats.empty();
    header.deep = spec.deep;
    header.channel_names.assign(spec.channelnames.begin(), spec.channelnames.end());
    header.exposure_time = double(spec.get_float_attribute("ExposureTime", 0.0f));
    const int channels = spec.nchannels;
    return std::make_unique<OiioReader>(std::move(in), channels);
  }

  bool write(const std::string& path, const WriteSpec& w, const float* pixels, const std::function<bool()>& keep_going,
             std::string& error) override {
    const std::size_t row_floats = std::size_t(w.width) * std::size_t(w.channels);
    return write_with(
        path, w, OIIO::TypeDesc::FLOAT, [&](int y0, int) { return pixels + std::size_t(y0) * row_floats; }, keep_going,
        error);
  }

  bool write_rows8(const std::string& path, const WriteSpec& w,
                   const std::function<void(int y0, int y1, unsigned char* rows)>& fill,
                   const std::function<bool()>& keep_going, std::string& error) override {
    std::vector<unsigned char> strip;
    const std::size_t row_bytes = std::size_t(w.width) * std::size_t(w.channels);
    return write_with(path, w, OIIO::TypeDesc::UINT8, [&](int y0, int y1) -> const void* {
      strip.resize(std::size_t(y1 - y0) * row_bytes);
      fill(y0, y1, strip.data());
      return strip.data();
    }, keep_going, error);
  }

  // write() and write_rows8(): `rows(y0, y1)` gives rows [y0, y1) of `format` samples.
  static bool write_with(const std::string& path, const WriteSpec& w, OIIO::TypeDesc format,
                         const std::function<const void*(int y0, int y1)>& rows,
                         const std::function<bool()>& keep_going, std::string& error) {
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
    if (w.png_filter >= 0) spec.attribute("png:filter", w.png_filter);
    if (w.exposure_time > 0.0) spec.attribute("ExposureTime", float(w.exposure_time));
    // Integer formats: OpenImageIO clamps the float -> integer conversion to [0,1].
    bool stopped = false;
    int next_row = 0;
    const bool ok = out->open(path, spec) && write_strips(*out, w, format, rows, keep_going, stopped, next_row);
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
  static bool write_strips(OIIO::ImageOutput& out, const WriteSpec& w, OIIO::TypeDesc format,
                           const std::function<const void*(int y0, int y1)>& rows,
                           const std::function<bool()>& keep_going, bool& stopped, int& y) {
    const OIIO::ImageSpec& spec = out.spec();
    const int rps = std::max(1, spec.get_int_attribute("tiff:RowsPerStrip", 64));
    const int strip = (kWriteStripRows + rps - 1) / rps * rps;
    for (y = 0; y < w.height; y += strip) {
      if (keep_going && !keep_going()) {
        stopped = true;
        return false;
      }
      const int end = std::min(y + strip, w.height);
      if (!out.write_scanlines(spec.y + y, spec.y + end, spec.z, format, rows(y, end))) {
        return false;
      }
    }
    return true;
  }

  bool resize(const float* src, int w, int h, int channels, float* dst, int dst_w, int dst_h, int y0, int y1,
              std::string& error) override {
    const std::shared_ptr<OIIO::Filter2D> filter =
        resize_filter(kResizeFilter, float(dst_w) / float(w), float(dst_h) / float(h));
    if (filter && filter->separable() && spread_floats(*filter, w, h, channels, dst_w, dst_h) <= kMaxSpreadFloats) {
      resize_separable(*filter, src, w, h, channels, dst, dst_w, dst_h, y0, y1);
      return true;
    }
    return library_resize(src, w, h, channels, dst, dst_w, dst_h, y0, y1, error);
  }
};

}  // namespace
}  // namespace chiaro::imageio

extern "C" __attribute__((visibility("default"))) chiaro::imageio::Backend* chiaro_imageio_backend_v1(int abi) {
  if (abi != chiaro::imageio::kAbiVersion) return nullptr;
  static chiaro::imageio::OiioBackend backend;
  return &backend;
}
