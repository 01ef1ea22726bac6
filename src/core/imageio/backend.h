// chiaro — the boundary between chiaro's core and the image library (OpenImageIO).
//
// chiaro's libraries never link OpenImageIO: loading it resolves ~260 dependent shared
// libraries (≈0.4 s), which every program would pay at start-up. Instead the image library
// lives in a separate shared module, libchiaro_imageio.so (src/core/imageio/
// oiio_module.cpp, the only code of chiaro that includes an OpenImageIO header), which core
// loads with dlopen() the first time an image is read, written or resized (image.cpp,
// image_module.cpp). This header is the whole interface: plain chiaro and standard types.
//
// Policy (which formats, size limits, messages, atomic writes) stays in core; the module
// only translates calls. It throws nothing: every failure comes back as `false` with the
// image library's own message (OIIO's geterror) in `error`, so no exception and no chiaro
// type with code crosses the boundary. Only memory exhaustion (std::bad_alloc) may
// propagate.
//
// ABI: the module and core are built from the same sources by the same build; the entry
// point's name carries kAbiVersion, and core also checks the module's chiaro version, so a
// stale module is refused with a message instead of misbehaving. Bump kAbiVersion whenever
// anything in this file changes.
//
// Thread-safety: every Backend function may be called from any thread concurrently; a
// Reader is used by one thread at a time. The Backend object lives until the process ends
// (the module is never unloaded); a Reader must be destroyed before that.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace chiaro::imageio {

inline constexpr int kAbiVersion = 7;

/// Per-sample storage type of a file.
enum class SampleType { UInt8, UInt16, Half, Float };

/// What a file's header declares.
struct HeaderInfo {
  int width = 0, height = 0, depth = 1, channels = 0;
  bool is_float = false;  ///< floating-point samples
  bool is_uint8 = false;  ///< 8-bit unsigned samples in every channel (read_uint8 reads them)
  bool deep = false;      ///< deep (multi-sample) data
  std::vector<std::string> channel_names;
  double exposure_time = 0.0;  ///< the "ExposureTime" attribute, 0 if absent
};

/// An open image file, positioned on its first subimage.
class Reader {
 public:
  virtual ~Reader() = default;
  /// Reads all channels of the first subimage as interleaved float into `pixels`
  /// (width * height * channels values). False with the decoder's message if it failed,
  /// including a decoder's warnings (libjpeg's "Premature end of JPEG file").
  virtual bool read_float(float* pixels, std::string& error) = 0;
  /// The same as the file's 8-bit samples (HeaderInfo::is_uint8 only; width * height *
  /// channels bytes): read_float gives v x (1/255) for each.
  virtual bool read_uint8(unsigned char* pixels, std::string& error) = 0;
};

/// Rows per strip of Backend::write: between strips a write can be stopped (Ctrl-C during
/// a large PNG's encoding stops within ~10 ms at 4096² instead of after the whole file).
inline constexpr int kWriteStripRows = 64;

/// How write() encodes the file.
struct WriteSpec {
  int width = 0, height = 0, channels = 0;
  SampleType type = SampleType::UInt8;     ///< every channel, or the widest of channel_types
  std::vector<SampleType> channel_types;   ///< empty, or one per channel (OpenEXR)
  std::vector<std::string> channel_names;  ///< empty, or one per channel
  int alpha_channel = -1, z_channel = -1;  ///< with channel_names: which is alpha / depth
  bool zip_compression = false;            ///< "compression" = "zip" (EXR, float TIFF)
  bool clear_date_time = false;            ///< "DateTime" = "" (no OpenEXR capDate, an empty TIFF DateTime)
  int png_compression_level = -1;          ///< "png:compressionLevel", -1: the default
  int png_filter = -1;                     ///< "png:filter" (libpng's PNG_FILTER_* bits), -1: libpng's choice
  double exposure_time = 0.0;              ///< "ExposureTime" when > 0
};

class Backend {
 public:
  virtual ~Backend() = default;
  /// The chiaro version (CHIARO_VERSION) the module was built from.
  virtual const char* chiaro_version() const = 0;
  /// The image library's name and version, for messages ("OpenImageIO 2.4.7").
  virtual std::string library_version() const = 0;
  /// Opens `path` with the reader of `format` only ("png", "jpeg", "tiff", "openexr"),
  /// reading just the header into `header`. Null, with the reason in `error`, on failure.
  virtual std::unique_ptr<Reader> open(const std::string& path, const char* format, HeaderInfo& header,
                                       std::string& error) = 0;
  /// Writes `pixels` (interleaved float, values converted and, for integer types, clamped
  /// to [0,1] by the library) to `path`; the format follows `path`'s extension. Not atomic
  /// by itself (core writes a temporary file and renames it). The rows go out in strips of
  /// kWriteStripRows (rounded up to a multiple of a TIFF's rows per strip), the bytes those
  /// of one whole-image write; before each strip `keep_going` (if set) is called on the
  /// calling thread, and when it returns false the file is closed unfinished and write()
  /// returns false with `error` empty (the caller removes the file). It must not throw.
  virtual bool write(const std::string& path, const WriteSpec& spec, const float* pixels,
                     const std::function<bool()>& keep_going, std::string& error) = 0;
  /// write() with 8-bit samples (spec.type UInt8) that `fill(y0, y1, rows)` puts in, strip
  /// by strip, rows [y0, y1) one after another (width * channels bytes each) into `rows`
  /// (room for one strip), instead of a whole float image: no float image and no
  /// conversion, the bytes those of write() of the samples / 255. `fill` must not throw.
  virtual bool write_rows8(const std::string& path, const WriteSpec& spec,
                           const std::function<void(int y0, int y1, unsigned char* rows)>& fill,
                           const std::function<bool()>& keep_going, std::string& error) = 0;
  /// Resamples `src` (w x h x channels float) into rows [y0, y1) of `dst` (dst_w x dst_h x
  /// channels; its other rows are not touched) with a Blackman–Harris filter sized to the
  /// scale factor (of the whole images), on the calling thread only. Each output pixel is a
  /// function of `src` and its position alone, so any split into row bands, resized
  /// concurrently, gives the same bytes as one call over all rows.
  virtual bool resize(const float* src, int w, int h, int channels, float* dst, int dst_w, int dst_h, int y0, int y1,
                      std::string& error) = 0;

  /// Makes OpenImageIO and OpenEXR do all their work on the calling thread (their thread
  /// pools start no thread): process-wide settings, for a process that owns itself.
  virtual void run_on_calling_thread() = 0;
};

}  // namespace chiaro::imageio

/// The module's one exported symbol: its Backend (a static object), or null if `abi` is
/// not kAbiVersion. The name carries the ABI version too (CHIARO_IMAGEIO_ENTRY).
#define CHIARO_IMAGEIO_ENTRY "chiaro_imageio_backend_v1"
extern "C" {
using chiaro_imageio_entry_fn = chiaro::imageio::Backend* (*)(int abi);
}
