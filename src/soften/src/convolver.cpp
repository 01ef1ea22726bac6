#include "chiaro/soften/convolver.h"

#include <fftw3.h>

#include <algorithm>
#include <complex>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <vector>

#include "chiaro/core/error.h"
#include "chiaro/core/fftw_lock.h"
#include "chiaro/core/huge_pages.h"

namespace chiaro {

namespace {

// Uninitialised: load_kernel fills its real plane before anything reads it, and the
// transforms write every spectrum value they read (a row's padding beyond cw is never read).
struct FloatBuffer {
  float* p = nullptr;
  explicit FloatBuffer(std::size_t n) : p(fftwf_alloc_real(n)) {
    if (!p) throw std::bad_alloc();
  }
  ~FloatBuffer() { fftwf_free(p); }
  FloatBuffer(const FloatBuffer&) = delete;
  FloatBuffer& operator=(const FloatBuffer&) = delete;
};

// The spectrum plane, on 2-MiB pages where the system gives them (Linux's transparent huge
// pages, chiaro/core/huge_pages.h) when it is large (kHugePageAdviceBytes or more; at 4096^2 it is 71 MB): the
// column transforms step through it a row (cstride complex values) at a time, so on 4-KiB
// pages every value of a column is on another page and the passes wait on the TLB. Aligned
// to 2 MiB, so as aligned for FFTW as fftwf_alloc_real's: the plans and the floats are the
// same either way.
struct SpectrumBuffer {
  static constexpr std::size_t kHuge = std::size_t(2) << 20;
  float* p = nullptr;
  bool huge = false;
  explicit SpectrumBuffer(std::size_t n) {
    const std::size_t bytes = (n * sizeof(float) + kHuge - 1) / kHuge * kHuge;
    huge = bytes >= kHugePageAdviceBytes;
    p = huge ? static_cast<float*>(std::aligned_alloc(kHuge, bytes)) : fftwf_alloc_real(n);
    if (!p) throw std::bad_alloc();
    if (huge) advise_huge_pages(p, bytes);  // a hint: refused, the same floats, more slowly
  }
  ~SpectrumBuffer() {
    if (huge) std::free(p);
    else fftwf_free(p);
  }
  SpectrumBuffer(const SpectrumBuffer&) = delete;
  SpectrumBuffer& operator=(const SpectrumBuffer&) = delete;
};

constexpr int kColumnBlock = 16;  // columns per column-transform task (128 bytes: no two threads share a prefetched line pair)

int round_up(int n, int m) { return (n + m - 1) / m * m; }

// Complex values per spectrum row for cw columns: a multiple of 8 (64 bytes, so every row is
// as aligned as the first), with an odd count of 64-byte lines. A column transform steps
// through the plane a row at a time; with a row of 2^k lines (cw = 2101 rounded to 2112 =
// 264 lines, 2^3 x 33) the values of one column fall into a few cache sets and evict each
// other, and the column passes take ~1.5x as long. Which plan FFTW makes does not depend
// on this (make_plans checks it): the floats are the same.
int odd_line_stride(int cw) {
  const int s = round_up(cw, 8);
  return (s / 8) % 2 ? s : s + 8;
}
int plain_spectrum_stride(int cw) { return round_up(cw, 16); }  // what the plans were first made for

// Whether two plans are the same algorithm (FFTW's description of each step and codelet):
// then they compute the same floats, whatever the strides they were made for.
bool same_plan(fftwf_plan a, fftwf_plan b) {
  if (!a || !b) return a == b;
  char* sa = fftwf_sprint_plan(a);
  char* sb = fftwf_sprint_plan(b);
  const bool same = sa && sb && std::strcmp(sa, sb) == 0;
  std::free(sa);
  std::free(sb);
  return same;
}

// Index i (any integer) reflected into [0, n): the even extension of period 2n, so the
// edge pixel repeats (... 1 0 | 0 1 ... n-1 | n-1 n-2 ...) and kernels wider than the
// image still see a mirrored image.
int reflect(int i, int n) {
  const int m = ((i % (2 * n)) + 2 * n) % (2 * n);
  return m < n ? m : 2 * n - 1 - m;
}

// For each index of a padded axis of `padded` samples, the image index it copies (or -1:
// zero). Zero: the image, then zeros. Mirror: the image, its reflection beyond the far
// edge for `radius` samples, zeros, and the reflection beyond the near edge in the last
// `radius` samples (where the circular convolution reads negative offsets).
std::vector<int> padding_map(int n, int padded, int radius, EdgeMode edges) {
  std::vector<int> map(std::size_t(padded), -1);
  for (int i = 0; i < n && i < padded; ++i) map[std::size_t(i)] = i;
  if (edges == EdgeMode::Mirror) {
    for (int t = 0; t < radius; ++t) {
      map[std::size_t(n + t)] = reflect(n + t, n);
      map[std::size_t(padded - 1 - t)] = reflect(-1 - t, n);
    }
  }
  return map;
}

}  // namespace

int fast_fft_size(int m) {
  for (int n = std::max(1, m);; ++n) {
    int r = n;
    for (int p : {2, 3, 5, 7})
      while (r % p == 0) r /= p;
    if (r == 1) return n;
  }
}

// A Convolver's column plans (the tails: for the last cw % kColumnBlock columns, if any).
struct ColumnPlans {
  fftwf_plan forward = nullptr, inverse = nullptr, forward_tail = nullptr, inverse_tail = nullptr;
  void destroy() {
    for (fftwf_plan plan : {forward, inverse, forward_tail, inverse_tail})
      if (plan) fftwf_destroy_plan(plan);
    forward = inverse = forward_tail = inverse_tail = nullptr;
  }
};

struct Convolver::Impl {
  int w, h;        // image size
  int pw, ph;      // transform size
  int cw;          // complex columns: pw / 2 + 1
  int rstride;     // floats per real row (aligned)
  int cstride;     // complex values per spectrum row: odd_line_stride(cw), or plain_spectrum_stride(cw)
  EdgeMode edges;
  std::vector<int> src_col, src_row;  // padding_map of each axis
  ThreadPool& pool;
  SpectrumBuffer spectrum;  // ph rows of cstride complex values (interleaved floats)
  // One real row (rstride floats) per worker of the pool: convolve() makes each padded row
  // there, transforms it into its spectrum row, and transforms a spectrum row back there,
  // so the real rows stay in cache (no ph x rstride plane is written and read again).
  // fftwf_alloc_real aligns them as the plane the row plans were made on, so the
  // new-array execute runs the same codelets: the same floats.
  std::vector<std::unique_ptr<FloatBuffer>> row_scratch;
  // The kernel's spectrum scaled by 1 / (pw * ph), by blocks of kColumnBlock columns (as
  // columns_product reads it): bin (x, y) at kernel_index(x, y).
  std::vector<std::complex<float>> kernel_spectrum;
  std::size_t kernel_index(int x, int y) const {
    return (std::size_t(x / kColumnBlock) * std::size_t(ph) + std::size_t(y)) * kColumnBlock + std::size_t(x % kColumnBlock);
  }
  fftwf_plan row_forward = nullptr, row_inverse = nullptr;
  fftwf_plan col_forward = nullptr, col_inverse = nullptr;            // kColumnBlock columns
  fftwf_plan col_forward_tail = nullptr, col_inverse_tail = nullptr;  // the remaining columns

  static int padded_size(int n, int k, EdgeMode e) { return e != EdgeMode::Wrap ? fast_fft_size(n + k - 1) : n; }

  Impl(int width, int height, const Image& kernel, EdgeMode e, ThreadPool& p, const Job& job)
      : w(width), h(height), pw(padded_size(width, kernel.width, e)), ph(padded_size(height, kernel.height, e)),
        cw(pw / 2 + 1), rstride(round_up(2 * cw, 16)), cstride(odd_line_stride(cw)), edges(e), pool(p),
        spectrum(std::size_t(2) * std::size_t(std::max(cstride, plain_spectrum_stride(cw))) * std::size_t(ph)) {
    for (int t = 0; t < pool.size(); ++t) row_scratch.push_back(std::make_unique<FloatBuffer>(std::size_t(rstride)));
    job.throw_if_cancelled("soften");  // between the steps that do not poll (allocation, planning)
    // The real plane (ph rows of rstride floats) that the row plans are made on and the
    // kernel is transformed in, for the set-up only.
    FloatBuffer real(std::size_t(rstride) * std::size_t(ph));
    make_plans(real.p);
    load_kernel(kernel, job, real.p);
  }

  /// Whether `kernel` needs the transform size this Impl has (then load_kernel may take it).
  bool fits(const Image& kernel) const {
    return padded_size(w, kernel.width, edges) == pw && padded_size(h, kernel.height, edges) == ph;
  }

  /// The kernel's spectrum: the kernel wrapped around the origin, transformed once (in
  /// `real`, a plane of ph rows of rstride floats; null: one made for it); and the padding
  /// maps, which depend on the kernel's radius.
  void load_kernel(const Image& kernel, const Job& job, float* real = nullptr) {
    job.throw_if_cancelled("soften");
    std::unique_ptr<FloatBuffer> own;
    if (!real) {
      own = std::make_unique<FloatBuffer>(std::size_t(rstride) * std::size_t(ph));
      real = own->p;
    }
    src_col = padding_map(w, pw, kernel.width / 2, edges);
    src_row = padding_map(h, ph, kernel.height / 2, edges);
    const int kx = kernel.width / 2, ky = kernel.height / 2;
    std::fill(real, real + std::size_t(rstride) * ph, 0.0f);
    job.check_in("soften");
    for (int y = 0; y < kernel.height; ++y) {
      for (int x = 0; x < kernel.width; ++x) {
        const int tx = ((x - kx) % pw + pw) % pw, ty = ((y - ky) % ph + ph) % ph;
        real[std::size_t(ty) * rstride + tx] += kernel.at(x, y);
      }
    }
    // The rows forward, then the columns (separate passes: the kernel is transformed once).
    split(ph, job, [&](int y, int) { fftwf_execute_dft_r2c(row_forward, real + std::size_t(y) * rstride, spec_row(y)); });
    job.check_in("soften");
    columns(col_forward, col_forward_tail, job);
    job.check_in("soften");
    const std::size_t blocks = std::size_t(cw + kColumnBlock - 1) / kColumnBlock;
    kernel_spectrum.assign(blocks * kColumnBlock * std::size_t(ph), 0.0f);
    const float scale = 1.0f / (float(pw) * float(ph));
    for (int y = 0; y < ph; ++y)
      for (int x = 0; x < cw; ++x) kernel_spectrum[kernel_index(x, y)] = bin(x, y) * scale;
  }

  ~Impl() {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    for (fftwf_plan plan : {row_forward, row_inverse, col_forward, col_inverse, col_forward_tail, col_inverse_tail})
      if (plan) fftwf_destroy_plan(plan);
  }

  fftwf_complex* spec_row(int y) const {
    return reinterpret_cast<fftwf_complex*>(spectrum.p) + std::size_t(y) * cstride;
  }
  std::complex<float>& bin(int x, int y) const { return reinterpret_cast<std::complex<float>*>(spec_row(y))[x]; }

  void make_plans(float* real) {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    const unsigned flags = FFTW_ESTIMATE;
    row_forward = fftwf_plan_dft_r2c_1d(pw, real, spec_row(0), flags);
    row_inverse = fftwf_plan_dft_c2r_1d(pw, spec_row(0), real, flags);
    const int tail = cw % kColumnBlock;
    auto col_plans = [&](int stride) {
      auto col_plan = [&](int howmany, int sign) {
        int n[1] = {ph};
        return fftwf_plan_many_dft(1, n, howmany, spec_row(0), nullptr, stride, 1, spec_row(0), nullptr, stride, 1,
                                   sign, flags);
      };
      ColumnPlans c;
      c.forward = col_plan(kColumnBlock, FFTW_FORWARD);
      c.inverse = col_plan(kColumnBlock, FFTW_BACKWARD);
      if (tail) {
        c.forward_tail = col_plan(tail, FFTW_FORWARD);
        c.inverse_tail = col_plan(tail, FFTW_BACKWARD);
      }
      return c;
    };
    ColumnPlans cols = col_plans(cstride);
    if (const int plain = plain_spectrum_stride(cw); plain != cstride) {
      // The spectrum's rows are padded to odd_line_stride(cw) on condition that FFTW plans the
      // columns as it would for the plain stride (a multiple of 16): else the plain stride.
      ColumnPlans ref = col_plans(plain);
      const bool same = same_plan(cols.forward, ref.forward) && same_plan(cols.inverse, ref.inverse) &&
                        same_plan(cols.forward_tail, ref.forward_tail) && same_plan(cols.inverse_tail, ref.inverse_tail);
      if (!same) {
        std::swap(cols, ref);
        cstride = plain;
      }
      ref.destroy();  // the plans not kept
    }
    col_forward = cols.forward;
    col_inverse = cols.inverse;
    col_forward_tail = cols.forward_tail;
    col_inverse_tail = cols.inverse_tail;
    if (!row_forward || !row_inverse || !col_forward || !col_inverse || (tail && (!col_forward_tail || !col_inverse_tail)))
      throw Error("FFTW could not plan a " + std::to_string(pw) + "x" + std::to_string(ph) + " transform");
  }

  // Rows and column blocks are split into contiguous chunks, kChunksPerThread per thread,
  // which the pool's threads take as they become free (a thread slowed by another process,
  // or by chunks that cost more, such as rows of zeros that cost less, does not hold up
  // the others); each row and each block of columns is transformed by the same plan
  // whatever the split, so the result does not depend on the thread count or on which
  // thread took a chunk. `job` is polled before each row or block (a cancelled pass stops
  // within one row's transform and throws: the buffers then hold no result, and the next
  // convolve starts over).
  static constexpr int kChunksPerThread = 32;
  template <class F>
  void split(int items, const Job& job, F&& f) {
    const int parts = pool.size() == 1 ? std::min(items, 1) : std::min(items, pool.size() * kChunksPerThread);
    pool.parallel_for(std::size_t(parts), [&](std::size_t t, int worker) {
      const int begin = int(t) * items / parts, end = int(t + 1) * items / parts;
      for (int i = begin; i < end && !job.cancelled(); ++i) f(i, worker);
    });
    job.throw_if_cancelled("soften");
  }

  void columns(fftwf_plan block, fftwf_plan tail, const Job& job) {
    const int blocks = (cw + kColumnBlock - 1) / kColumnBlock;
    split(blocks, job, [&](int b, int) {
      fftwf_complex* p = spec_row(0) + std::size_t(b) * kColumnBlock;
      const bool partial = (b + 1) * kColumnBlock > cw;
      fftwf_execute_dft(partial ? tail : block, p, p);
    });
  }

  // The forward column transforms, the product with the kernel's spectrum and the inverse
  // column transforms, one block of columns at a time while it is in cache: each value
  // goes through the same plans and the same product as in three separate passes.
  void columns_product(const Job& job) {
    const int blocks = (cw + kColumnBlock - 1) / kColumnBlock;
    split(blocks, job, [&](int b, int) {
      fftwf_complex* p = spec_row(0) + std::size_t(b) * kColumnBlock;
      const bool partial = (b + 1) * kColumnBlock > cw;
      fftwf_execute_dft(partial ? col_forward_tail : col_forward, p, p);
      const int x0 = b * kColumnBlock, x1 = std::min(cw, x0 + kColumnBlock);
      for (int y = 0; y < ph; ++y) {
        std::complex<float>* sp = reinterpret_cast<std::complex<float>*>(spec_row(y)) + x0;
        const std::complex<float>* k = &kernel_spectrum[kernel_index(x0, y)];
        for (int x = 0; x < x1 - x0; ++x) sp[x] *= k[x];
      }
      fftwf_execute_dft(partial ? col_inverse_tail : col_inverse, p, p);
    });
  }

  void convolve(const Convolver::RowLoad& load, const Convolver::RowStore& store, const Job& job) {
    job.throw_if_cancelled("soften");
    // The padded rows and their row transforms in one pass; a row of zeros (beyond the
    // image and its mirrored margin) has a spectrum of zeros, set without a transform.
    split(ph, job, [&](int y, int worker) {
      const int sy = src_row[std::size_t(y)];
      if (sy < 0) {
        float* sp = reinterpret_cast<float*>(spec_row(y));
        std::fill(sp, sp + 2 * std::size_t(cw), 0.0f);
        return;
      }
      float* r = row_scratch[std::size_t(worker)]->p;
      load(sy, r);
      std::fill(r + w, r + rstride, 0.0f);
      if (edges == EdgeMode::Mirror) {
        for (int x = w; x < pw; ++x) {
          const int sx = src_col[std::size_t(x)];
          if (sx >= 0) r[x] = r[sx];
        }
      }
      fftwf_execute_dft_r2c(row_forward, r, spec_row(y));
    });
    job.check_in("soften");
    columns_product(job);
    job.check_in("soften");
    // Only the rows of the image are transformed back (the padding's are not read).
    split(h, job, [&](int y, int worker) {
      float* r = row_scratch[std::size_t(worker)]->p;
      fftwf_execute_dft_c2r(row_inverse, spec_row(y), r);
      store(y, r);
    });
    job.check_in("soften");
  }
};

namespace {
void check_kernel(int width, int height, const Image& kernel, EdgeMode edges) {
  if (width < 1 || height < 1) throw Error("convolution: empty image");
  if (kernel.channels != 1 || kernel.width % 2 == 0 || kernel.height % 2 == 0) {
    throw Error("convolution: the kernel must be 1-channel with odd width and height");
  }
  if (edges == EdgeMode::Wrap && (kernel.width > width || kernel.height > height)) {
    throw Error("convolution: the blur kernel (" + std::to_string(kernel.width) + "x" +
                std::to_string(kernel.height) + " px) is larger than the tiled mask (" + std::to_string(width) +
                "x" + std::to_string(height) + ")");
  }
}
}  // namespace

Convolver::Convolver(int width, int height, const Image& kernel, EdgeMode edges, ThreadPool& pool, const Job& job) {
  check_kernel(width, height, kernel, edges);
  impl_ = std::make_unique<Impl>(width, height, kernel, edges, pool, job);
}

bool Convolver::set_kernel(const Image& kernel, const Job& job) {
  check_kernel(impl_->w, impl_->h, kernel, impl_->edges);
  if (impl_->fits(kernel)) {
    impl_->load_kernel(kernel, job);
    return true;
  }
  impl_ = std::make_unique<Impl>(impl_->w, impl_->h, kernel, impl_->edges, impl_->pool, job);
  return false;
}

EdgeMode Convolver::edges() const { return impl_->edges; }

Convolver::~Convolver() = default;

void Convolver::convolve(const float* in, float* out, const Job& job) {
  const int w = impl_->w;
  impl_->convolve([&](int y, float* row) { std::copy(in + std::size_t(y) * w, in + std::size_t(y + 1) * w, row); },
                  [&](int y, const float* row) { std::copy(row, row + w, out + std::size_t(y) * w); }, job);
}

void Convolver::convolve_rows(const RowLoad& load, const RowStore& store, const Job& job) {
  impl_->convolve(load, store, job);
}

Image Convolver::convolve(const Image& image, const Job& job) {
  CHIARO_CHECK(image.width == impl_->w && image.height == impl_->h);
  Image out(image.width, image.height, image.channels);
  std::vector<float> plane(std::size_t(image.width) * image.height);
  for (int c = 0; c < image.channels; ++c) {
    for (std::size_t i = 0; i < plane.size(); ++i) plane[i] = image.pixels[i * image.channels + c];
    convolve(plane.data(), plane.data(), job);
    for (std::size_t i = 0; i < plane.size(); ++i) out.pixels[i * image.channels + c] = plane[i];
  }
  return out;
}

int Convolver::padded_width() const { return impl_->pw; }
int Convolver::padded_height() const { return impl_->ph; }
int Convolver::spectrum_stride() const { return impl_->cstride; }

Image convolve_direct(const Image& image, const Image& kernel, EdgeMode edges) {
  Image out(image.width, image.height, image.channels);
  const int kx = kernel.width / 2, ky = kernel.height / 2;
  for (int c = 0; c < image.channels; ++c) {
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        double sum = 0;
        for (int j = 0; j < kernel.height; ++j) {
          for (int i = 0; i < kernel.width; ++i) {
            int sx = x - (i - kx), sy = y - (j - ky);
            if (edges == EdgeMode::Wrap) {
              sx = ((sx % image.width) + image.width) % image.width;
              sy = ((sy % image.height) + image.height) % image.height;
            } else if (edges == EdgeMode::Mirror) {
              sx = reflect(sx, image.width);
              sy = reflect(sy, image.height);
            } else if (sx < 0 || sy < 0 || sx >= image.width || sy >= image.height) {
              continue;
            }
            sum += double(kernel.at(i, j)) * image.at(sx, sy, c);
          }
        }
        out.at(x, y, c) = float(sum);
      }
    }
  }
  return out;
}

}  // namespace chiaro
