#include "chiaro/composite/blend.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "chiaro/core/error.h"
#include "chiaro/core/huge_pages.h"

namespace chiaro {

namespace {

// ---- work split --------------------------------------------------------------------

// Calls fn(y0, y1, worker) over contiguous bands of [0, rows). The bands (a few per
// thread, for balance) only decide who computes a row, never how: results are the same
// for any split.
template <typename Fn>
void for_row_bands(ThreadPool& pool, int rows, const Fn& fn) {
  if (rows <= 0) return;
  const int bands = pool.size() == 1 ? 1 : std::min(rows, 4 * pool.size());
  pool.parallel_for(std::size_t(bands), [&](std::size_t b, int worker) {
    const int y0 = int(std::int64_t(rows) * int(b) / bands);
    const int y1 = int(std::int64_t(rows) * (int(b) + 1) / bands);
    if (y1 > y0) fn(y0, y1, worker);
  });
}

// Per-worker scratch rows.
struct Scratch {
  std::vector<std::vector<float>> a, b;
  Scratch(int workers, std::size_t size) : a(std::size_t(workers), std::vector<float>(size)), b(a) {}
};

inline const float* row_of(const Image& im, int y) { return im.pixels.data() + std::size_t(y) * im.width * im.channels; }
inline float* row_of(Image& im, int y) { return im.pixels.data() + std::size_t(y) * im.width * im.channels; }
inline int clampi(int v, int lo, int hi) { return v < lo ? lo : v > hi ? hi : v; }

// ---- reduce --------------------------------------------------------------------------

// Row m of the reduced level, into out (wd pixels): vertical 5-tap over rows 2m-2..2m+2 of
// `src` (clamped) into tp (padded by 2 pixels each side), then horizontal 5-tap at even
// columns. The filter is applied unscaled and the result scaled by 1/256 (exact: a power
// of two).
template <int CT>
void reduce_row(const Image& src, int m, float* out, int wd, float* tp, int cdyn) {
  const int C = CT ? CT : cdyn;
  const int ws = src.width, hs = src.height, n = ws * C;
  const float* r0 = row_of(src, clampi(2 * m - 2, 0, hs - 1));
  const float* r1 = row_of(src, clampi(2 * m - 1, 0, hs - 1));
  const float* r2 = row_of(src, clampi(2 * m, 0, hs - 1));
  const float* r3 = row_of(src, clampi(2 * m + 1, 0, hs - 1));
  const float* r4 = row_of(src, clampi(2 * m + 2, 0, hs - 1));
  float* t = tp + 2 * C;
  for (int i = 0; i < n; ++i) t[i] = (r0[i] + r4[i]) + 4.0f * (r1[i] + r3[i]) + 6.0f * r2[i];
  for (int c = 0; c < C; ++c) {
    t[-2 * C + c] = t[-C + c] = t[c];
    t[n + c] = t[n + C + c] = t[n - C + c];
  }
  for (int x = 0; x < wd; ++x) {
    const float* q = t + 2 * x * C;
    for (int c = 0; c < C; ++c) {
      out[x * C + c] = ((q[c - 2 * C] + q[c + 2 * C]) + 4.0f * (q[c - C] + q[c + C]) + 6.0f * q[c]) * (1.0f / 256.0f);
    }
  }
}

void reduce_row_any(const Image& src, int m, float* out, int wd, float* tp) {
  switch (src.channels) {
    case 1: return reduce_row<1>(src, m, out, wd, tp, 1);
    case 3: return reduce_row<3>(src, m, out, wd, tp, 3);
    case 4: return reduce_row<4>(src, m, out, wd, tp, 4);
    default: return reduce_row<0>(src, m, out, wd, tp, src.channels);
  }
}

// ---- expand --------------------------------------------------------------------------

// Columns x0..x1 of row y of the expansion of a level of width ws (to width 2*ws or
// 2*ws-1), into e[x*C + c]. Vertical: even y = 2m -> (s[m-1] + 6 s[m] + s[m+1]) / 8 with
// a = s[m-1], b = s[m], c = s[m+1]; odd y = 2m+1 -> (s[m] + s[m+1]) / 2 with a = s[m],
// b = s[m+1] (rows already clamped by the caller); horizontal likewise, columns clamped.
// tp: scratch of (ws+2)*C.
template <int CT>
void expand_row(const float* a, const float* b, const float* c2, bool odd_row, int ws, int x0, int x1, float* tp,
                float* e, int cdyn) {
  const int C = CT ? CT : cdyn;
  const int j0 = std::max(0, (x0 >> 1) - 1), j1 = std::min(ws - 1, (x1 >> 1) + 1);
  float* t = tp + C;  // t[j*C + c], j in [-1, ws]
  if (odd_row) {
    for (int i = j0 * C; i < (j1 + 1) * C; ++i) t[i] = (a[i] + b[i]) * 0.5f;
  } else {
    for (int i = j0 * C; i < (j1 + 1) * C; ++i) t[i] = ((a[i] + c2[i]) + 6.0f * b[i]) * 0.125f;
  }
  for (int c = 0; c < C; ++c) {
    t[-C + c] = t[c];
    t[ws * C + c] = t[(ws - 1) * C + c];
  }
  auto even = [&](int x) {
    const float* q = t + (x >> 1) * C;
    for (int c = 0; c < C; ++c) e[x * C + c] = ((q[c - C] + q[c + C]) + 6.0f * q[c]) * 0.125f;
  };
  auto odd = [&](int x) {
    const float* q = t + (x >> 1) * C;
    for (int c = 0; c < C; ++c) e[x * C + c] = (q[c] + q[c + C]) * 0.5f;
  };
  int x = x0;
  if (x & 1) odd(x++);
  for (; x + 1 <= x1; x += 2) {
    const float* q = t + (x >> 1) * C;
    float* o = e + x * C;
    for (int c = 0; c < C; ++c) {
      o[c] = ((q[c - C] + q[c + C]) + 6.0f * q[c]) * 0.125f;
      o[C + c] = (q[c] + q[c + C]) * 0.5f;
    }
  }
  if (x == x1) even(x);
}

void expand_row_any(int channels, const float* a, const float* b, const float* c, bool odd_row, int ws, int x0,
                    int x1, float* tp, float* e) {
  switch (channels) {
    case 1: return expand_row<1>(a, b, c, odd_row, ws, x0, x1, tp, e, 1);
    case 3: return expand_row<3>(a, b, c, odd_row, ws, x0, x1, tp, e, 3);
    case 4: return expand_row<4>(a, b, c, odd_row, ws, x0, x1, tp, e, 4);
    default: return expand_row<0>(a, b, c, odd_row, ws, x0, x1, tp, e, channels);
  }
}

// Row y of the expansion of `src` (columns x0..x1) into e; row(m) gives row m of src.
template <typename RowFn>
void expand_image_row(const Image& src, const RowFn& row, int y, int x0, int x1, float* tp, float* e) {
  const int m = y >> 1, last = src.height - 1;
  if (y & 1) {
    expand_row_any(src.channels, row(clampi(m, 0, last)), row(clampi(m + 1, 0, last)), nullptr, true, src.width, x0,
                   x1, tp, e);
  } else {
    expand_row_any(src.channels, row(clampi(m - 1, 0, last)), row(clampi(m, 0, last)), row(clampi(m + 1, 0, last)),
                   false, src.width, x0, x1, tp, e);
  }
}

// acc[x] += w[x] * (g[x] - e[x]) for x in [x0, x1] (e = nullptr: acc += w * g).
template <int CT>
void accumulate(float* acc, const float* w, const float* g, const float* e, int x0, int x1, int cdyn) {
  const int C = CT ? CT : cdyn;
  if (e) {
    for (int x = x0; x <= x1; ++x) {
      const float wx = w[x];
      for (int c = 0; c < C; ++c) acc[x * C + c] += wx * (g[x * C + c] - e[x * C + c]);
    }
  } else {
    for (int x = x0; x <= x1; ++x) {
      const float wx = w[x];
      for (int c = 0; c < C; ++c) acc[x * C + c] += wx * g[x * C + c];
    }
  }
}

void accumulate_any(int channels, float* acc, const float* w, const float* g, const float* e, int x0, int x1) {
  switch (channels) {
    case 1: return accumulate<1>(acc, w, g, e, x0, x1, 1);
    case 3: return accumulate<3>(acc, w, g, e, x0, x1, 3);
    case 4: return accumulate<4>(acc, w, g, e, x0, x1, 4);
    default: return accumulate<0>(acc, w, g, e, x0, x1, channels);
  }
}

// The first and last non-zero entries of a weight row; false if all are zero.
bool nonzero_span(const float* w, int n, int& x0, int& x1) {
  x0 = 0;
  while (x0 < n && w[x0] == 0.0f) ++x0;
  if (x0 == n) return false;
  x1 = n - 1;
  while (w[x1] == 0.0f) --x1;
  return true;
}

void check_size(const Image& im, int w, int h, int c, const char* what) {
  if (im.width != w || im.height != h || im.channels != c) {
    throw Error(std::string("blend: ") + what + " is " + std::to_string(im.width) + "x" + std::to_string(im.height) +
                "x" + std::to_string(im.channels) + ", expected " + std::to_string(w) + "x" + std::to_string(h) + "x" +
                std::to_string(c));
  }
}

}  // namespace

BlendMode parse_blend_mode(const std::string& text, const std::string& option) {
  if (text == "pyramid") return BlendMode::Pyramid;
  if (text == "alpha") return BlendMode::Alpha;
  throw Error(option + " '" + text + "': expected 'pyramid' or 'alpha'");
}

int auto_pyramid_levels(int width, int height) {
  int levels = 0;
  while (std::min((width + 1) / 2, (height + 1) / 2) >= 12) {
    width = (width + 1) / 2;
    height = (height + 1) / 2;
    ++levels;
  }
  return levels;
}

int pyramid_reach(int levels) { return levels <= 0 ? 0 : levels >= 29 ? std::numeric_limits<int>::max() : 4 * ((1 << levels) - 1); }

int levels_within(double px) {
  int levels = 0;
  while (levels < 30 && double(pyramid_reach(levels + 1)) <= px) ++levels;
  return levels;
}

Image pyramid_reduce(const Image& image, ThreadPool& pool) {
  Image out = make_large_image((image.width + 1) / 2, (image.height + 1) / 2, image.channels);
  Scratch s(pool.size(), std::size_t(image.width + 4) * image.channels);
  for_row_bands(pool, out.height, [&](int y0, int y1, int wk) {
    for (int m = y0; m < y1; ++m) reduce_row_any(image, m, row_of(out, m), out.width, s.a[std::size_t(wk)].data());
  });
  return out;
}

Image pyramid_expand(const Image& image, int width, int height, ThreadPool& pool) {
  CHIARO_CHECK_OP((width + 1) / 2, ==, image.width);
  CHIARO_CHECK_OP((height + 1) / 2, ==, image.height);
  Image out = make_large_image(width, height, image.channels);
  Scratch s(pool.size(), std::size_t(image.width + 2) * image.channels);
  auto row = [&](int m) { return row_of(image, m); };
  for_row_bands(pool, height, [&](int y0, int y1, int wk) {
    for (int y = y0; y < y1; ++y) expand_image_row(image, row, y, 0, width - 1, s.a[std::size_t(wk)].data(), row_of(out, y));
  });
  return out;
}

// ---- PyramidBlender ------------------------------------------------------------------

PyramidBlender::PyramidBlender(int width, int height, int channels, ThreadPool& pool, int levels) : pool_(pool) {
  CHIARO_CHECK(width > 0 && height > 0 && channels > 0);
  if (levels <= 0) levels = auto_pyramid_levels(width, height);
  int w = width, h = height;
  acc_.push_back(make_large_image(w, h, channels));
  gauss_.emplace_back();
  wgauss_.emplace_back();
  for (int l = 0; l < levels && (w > 1 || h > 1); ++l) {
    w = (w + 1) / 2;
    h = (h + 1) / 2;
    acc_.push_back(make_large_image(w, h, channels));
    gauss_.push_back(make_large_image(w, h, channels));
    wgauss_.push_back(make_large_image(w, h, 1));
  }
}

void PyramidBlender::add(const Image& exposure, const Image& weight) {
  const int L = levels(), C = acc_[0].channels;
  check_size(exposure, acc_[0].width, acc_[0].height, C, "exposure");
  check_size(weight, acc_[0].width, acc_[0].height, 1, "weight map");
  auto g = [&](int l) -> const Image& { return l == 0 ? exposure : gauss_[std::size_t(l)]; };
  auto gw = [&](int l) -> const Image& { return l == 0 ? weight : wgauss_[std::size_t(l)]; };
  const std::size_t row = std::size_t(acc_[0].width + 4) * C;
  Scratch s(pool_.size(), row), halo(pool_.size(), row);
  // One pass per level l < L over the rows of level l: each band computes the rows of
  // G[l+1] (exposure and weight) it owns (those of its even rows), plus one row beyond
  // each end into scratch (the same arithmetic as their owner's), and, as soon as the
  // G[l+1] rows a level-l row needs are there, adds
  //   acc[l] += G(w)[l] * (G(e)[l] - expand(G(e)[l+1]))
  // while the level-l rows just read for the reduce are still in cache.
  for (int l = 0; l < L; ++l) {
    const Image& src = g(l);
    const Image& wsrc = gw(l);
    Image& dst = gauss_[std::size_t(l) + 1];
    Image& wdst = wgauss_[std::size_t(l) + 1];
    Image& acc = acc_[std::size_t(l)];
    const int hs = dst.height;
    for_row_bands(pool_, acc.height, [&](int y0, int y1, int wk) {
      float* tp = s.a[std::size_t(wk)].data();
      float* e = s.b[std::size_t(wk)].data();
      float* halo_lo = halo.a[std::size_t(wk)].data();
      float* halo_hi = halo.b[std::size_t(wk)].data();
      const int own0 = (y0 + 1) / 2, own1 = (y1 + 1) / 2;  // G[l+1] rows [own0, own1)
      const int m_lo = std::max(0, (y0 & 1) ? y0 >> 1 : (y0 >> 1) - 1);
      const int m_hi = std::min(hs - 1, ((y1 - 1) >> 1) + 1);
      auto grow = [&](int m) -> float* { return m < own0 ? halo_lo : m >= own1 ? halo_hi : row_of(dst, m); };
      auto crow = [&](int m) -> const float* { return grow(m); };
      int next = y0;  // the next level-l row to accumulate
      auto accumulate_ready = [&](int m_done) {
        for (; next < y1 && std::min(hs - 1, (next >> 1) + 1) <= m_done; ++next) {
          const float* w = row_of(wsrc, next);
          int x0, x1;
          if (!nonzero_span(w, acc.width, x0, x1)) continue;
          expand_image_row(dst, crow, next, x0, x1, tp, e);
          accumulate_any(C, row_of(acc, next), w, row_of(src, next), e, x0, x1);
        }
      };
      for (int m = m_lo; m <= m_hi; ++m) {
        reduce_row_any(src, m, grow(m), dst.width, tp);
        if (m >= own0 && m < own1) reduce_row_any(wsrc, m, row_of(wdst, m), wdst.width, tp);
        accumulate_ready(m);
      }
      accumulate_ready(hs - 1);
    });
  }
  // The top level takes G(w)[L] * G(e)[L].
  Image& top = acc_[std::size_t(L)];
  for_row_bands(pool_, top.height, [&](int y0, int y1, int) {
    for (int y = y0; y < y1; ++y) {
      const float* w = row_of(gw(L), y);
      int x0, x1;
      if (nonzero_span(w, top.width, x0, x1)) accumulate_any(C, row_of(top, y), w, row_of(g(L), y), nullptr, x0, x1);
    }
  });
}

Image PyramidBlender::finish() {
  Scratch s(pool_.size(), std::size_t(acc_[0].width + 4) * acc_[0].channels);
  const int C = acc_[0].channels;
  for (int l = levels() - 1; l >= 0; --l) {
    Image& acc = acc_[std::size_t(l)];
    const Image& up = acc_[std::size_t(l) + 1];
    auto row = [&](int m) { return row_of(up, m); };
    for_row_bands(pool_, acc.height, [&](int y0, int y1, int wk) {
      float* tp = s.a[std::size_t(wk)].data();
      float* e = s.b[std::size_t(wk)].data();
      for (int y = y0; y < y1; ++y) {
        expand_image_row(up, row, y, 0, acc.width - 1, tp, e);
        float* a = row_of(acc, y);
        for (int i = 0; i < acc.width * C; ++i) a[i] += e[i];
      }
    });
  }
  Image out = std::move(acc_[0]);
  acc_.clear();
  gauss_.clear();
  wgauss_.clear();
  return out;
}

// ---- AlphaBlender --------------------------------------------------------------------

AlphaBlender::AlphaBlender(int width, int height, int channels, ThreadPool& pool)
    : pool_(pool), acc_(make_large_image(width, height, channels)) {}

void AlphaBlender::add(const Image& exposure, const Image& weight) {
  check_size(exposure, acc_.width, acc_.height, acc_.channels, "exposure");
  check_size(weight, acc_.width, acc_.height, 1, "weight map");
  for_row_bands(pool_, acc_.height, [&](int y0, int y1, int) {
    for (int y = y0; y < y1; ++y) {
      const float* w = row_of(weight, y);
      int x0, x1;
      if (nonzero_span(w, acc_.width, x0, x1)) {
        accumulate_any(acc_.channels, row_of(acc_, y), w, row_of(exposure, y), nullptr, x0, x1);
      }
    }
  });
}

Image AlphaBlender::finish() { return std::move(acc_); }

std::unique_ptr<Blender> make_blender(BlendMode mode, int width, int height, int channels, ThreadPool& pool,
                                      int levels) {
  if (mode == BlendMode::Alpha) return std::make_unique<AlphaBlender>(width, height, channels, pool);
  return std::make_unique<PyramidBlender>(width, height, channels, pool, levels);
}

Image blend_exposures(const std::vector<Image>& exposures, const std::vector<Image>& weights, BlendMode mode,
                      ThreadPool& pool, int levels) {
  CHIARO_CHECK_OP(exposures.size(), ==, weights.size());
  CHIARO_CHECK(!exposures.empty());
  auto blender = make_blender(mode, exposures[0].width, exposures[0].height, exposures[0].channels, pool, levels);
  for (std::size_t i = 0; i < exposures.size(); ++i) blender->add(exposures[i], weights[i]);
  return blender->finish();
}

// ---- Gaussian blur -------------------------------------------------------------------

void gaussian_blur(Image& image, double sigma, ThreadPool& pool) {
  if (!(sigma > 0.0) || image.empty()) return;
  const int r = int(std::ceil(3.0 * sigma));
  std::vector<double> kd(std::size_t(2 * r + 1));
  double sum = 0.0;
  for (int d = -r; d <= r; ++d) sum += kd[std::size_t(d + r)] = std::exp(-0.5 * d * d / (sigma * sigma));
  std::vector<float> k(kd.size());
  for (std::size_t i = 0; i < kd.size(); ++i) k[i] = float(kd[i] / sum);
  const int W = image.width, H = image.height, C = image.channels;
  Image tmp = make_large_image(W, H, C);
  Scratch s(pool.size(), std::size_t(W + 2 * r) * C);
  // Horizontal: each row padded by r clamped pixels.
  for_row_bands(pool, H, [&](int y0, int y1, int wk) {
    float* p = s.a[std::size_t(wk)].data();
    for (int y = y0; y < y1; ++y) {
      const float* in = row_of(image, y);
      for (int x = -r; x < W + r; ++x) {
        const float* q = in + clampi(x, 0, W - 1) * C;
        for (int c = 0; c < C; ++c) p[(x + r) * C + c] = q[c];
      }
      float* out = row_of(tmp, y);
      for (int i = 0; i < W * C; ++i) {
        float v = 0.0f;
        for (int d = 0; d <= 2 * r; ++d) v += k[std::size_t(d)] * p[i + d * C];
        out[i] = v;
      }
    }
  });
  // Vertical, a row at a time (vectorises along the row).
  for_row_bands(pool, H, [&](int y0, int y1, int) {
    for (int y = y0; y < y1; ++y) {
      float* out = row_of(image, y);
      std::fill(out, out + std::size_t(W) * C, 0.0f);
      for (int d = -r; d <= r; ++d) {
        const float* in = row_of(tmp, clampi(y + d, 0, H - 1));
        const float kk = k[std::size_t(d + r)];
        for (int i = 0; i < W * C; ++i) out[i] += kk * in[i];
      }
    }
  });
}

}  // namespace chiaro
