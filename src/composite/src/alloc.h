// chiaro composite (internal) — large images allocated on transparent huge pages.
//
// First-touching memory a 4 KiB page at a time is slow on some virtual machines (about
// 1 s for 256 MB on the 2-core reference VM, 40 ms with 2 MiB pages). The hint changes
// nothing but speed.
#pragma once

#include <cstdint>

#include "chiaro/core/image.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace chiaro::composite_detail {

/// An Image of w x h x c filled with `fill`, its buffer advised as huge pages first.
inline Image make_image(int w, int h, int c, float fill = 0.0f) {
  Image im;
  im.width = w;
  im.height = h;
  im.channels = c;
  const std::size_t n = std::size_t(w) * h * c;
  im.pixels.reserve(n);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
  if (n * sizeof(float) >= 4 * kHuge) {
    const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(im.pixels.data()) + kHuge - 1) & ~(kHuge - 1);
    const std::uintptr_t end = reinterpret_cast<std::uintptr_t>(im.pixels.data() + n) & ~(kHuge - 1);
    if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  }
#endif
  im.pixels.resize(n, fill);
  return im;
}

}  // namespace chiaro::composite_detail
