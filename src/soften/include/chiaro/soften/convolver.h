// chiaro soften — 2-D convolution by FFT (FFTW3, single precision).
//
// A Convolver is made once for an image size, a kernel and an edge mode, and then
// convolves any number of images of that size (an animation's frames): the FFTW plans
// and the kernel's spectrum are computed once. Edges: Zero pads the image with zeros to
// at least (W + kw - 1) x (H + kh - 1), so nothing wraps from one edge to the other;
// Mirror fills that padding with the image reflected across its edges (the edge pixel
// repeated: ... b a | a b ...), as if the image went on beyond its frame, at the same
// transform size and cost; Wrap convolves circularly (a tileable result from a tileable
// input).
//
// Threads: the 2-D transform is done as row transforms then column transforms, split
// over the thread pool in chunks of rows and of blocks of columns that the threads take as
// they become free, each row and block computed by the same single-threaded FFTW plan; so
// the result is the same bytes for any thread count. Plans use FFTW_ESTIMATE,
// which chooses the same algorithm every run (FFTW_MEASURE would not be reproducible).
// convolve() may not be called concurrently on one Convolver.
#pragma once

#include <functional>
#include <memory>

#include "chiaro/core/context.h"
#include "chiaro/core/image.h"
#include "chiaro/core/thread_pool.h"

namespace chiaro {

enum class EdgeMode { Zero, Mirror, Wrap };

class Convolver {
 public:
  /// `kernel`: 1 channel, odd width and height, centre pixel = origin. In Wrap mode it
  /// must not be larger than the image. Throws chiaro::Error otherwise. The kernel's
  /// transform polls `job` as convolve() does.
  Convolver(int width, int height, const Image& kernel, EdgeMode edges, ThreadPool& pool, const Job& job = {});
  ~Convolver();
  Convolver(const Convolver&) = delete;
  Convolver& operator=(const Convolver&) = delete;

  /// Takes another kernel (same rules as the constructor) for the same size and edges: the
  /// result is the same bytes as a new Convolver's. When it needs the same transform size
  /// the buffers and plans are kept (no allocation: what makes a live preview fast);
  /// returns whether they were. A cancellation of `job` throws (then the Convolver must be
  /// given a kernel again before it convolves).
  bool set_kernel(const Image& kernel, const Job& job = {});
  EdgeMode edges() const;

  /// out = in * kernel; `in` and `out` hold width*height floats (may be the same array).
  /// `job` is polled before each row and block of columns of the transforms: a cancellation
  /// throws Error(ErrorKind::Interrupted) within one row's transform, `out` then holds no
  /// result and the Convolver stays usable. job.check_in (Job::poll) is called on the
  /// calling thread after each pass (the rows in and forward; the columns forward, times
  /// the kernel and back, a block of columns at a time; the rows back and out).
  void convolve(const float* in, float* out, const Job& job = {});
  /// Writes row y (0 <= y < height) of the input: width floats.
  using RowLoad = std::function<void(int y, float* row)>;
  /// Takes row y of the result: width floats.
  using RowStore = std::function<void(int y, const float* row)>;
  /// The same bytes as convolve(), the input given and the result taken a row at a time
  /// (so a caller makes its input and uses the result without planes of its own). `load`
  /// may be called more than once for a row (the mirrored margin) and, like `store`, from
  /// the pool's threads at once for different rows; every load comes before any store.
  void convolve_rows(const RowLoad& load, const RowStore& store, const Job& job = {});
  /// Convolves every channel of an image of this size.
  Image convolve(const Image& image, const Job& job = {});

  int padded_width() const;
  int padded_height() const;
  /// Complex values per row of the spectrum plane: padded_width() / 2 + 1 rounded up to a
  /// multiple of 8 with an odd count of 64-byte lines (column transforms then do not evict
  /// their own values from the caches), or to a multiple of 16 where FFTW would plan the
  /// column transforms differently for that stride. Either way the same floats.
  int spectrum_stride() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The smallest n >= m whose prime factors are 2, 3, 5 and 7 (fast FFT sizes).
int fast_fft_size(int m);

/// Direct (spatial) convolution, for tests: the same edge conventions as Convolver.
Image convolve_direct(const Image& image, const Image& kernel, EdgeMode edges);

}  // namespace chiaro
