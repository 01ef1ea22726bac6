// chiaro core — large buffers on transparent huge pages.
//
// First-touching memory a 4 KiB page at a time is slow on some virtual machines: on the
// 2-core reference VM about 1 s per 256 MB (each page fault a trip through the
// hypervisor), against ~40 ms with 2 MiB pages. The advice is a hint (Linux' madvise with
// MADV_HUGEPAGE, which the usual "madvise" setting of transparent huge pages honours): it
// changes nothing but speed, and does nothing elsewhere or for small blocks. Give it before
// anything writes the block. Any thread.
#pragma once

#include <cstddef>

#include "chiaro/core/image.h"

namespace chiaro {

/// Blocks smaller than this are left alone (they may share pages with other blocks).
inline constexpr std::size_t kHugePageAdviceBytes = std::size_t(8) << 20;

/// Advises the whole 2-MiB pages inside [p, p + bytes) as huge pages, when bytes >=
/// kHugePageAdviceBytes. Errors are ignored.
void advise_huge_pages(void* p, std::size_t bytes) noexcept;

/// An Image of w x h x c filled with `fill`, its buffer advised as huge pages before the fill.
Image make_large_image(int w, int h, int c, float fill = 0.0f);

}  // namespace chiaro
