// chiaro (the program) — large allocations advised as transparent huge pages.
//
// First-touching memory a 4 KiB page at a time is slow on some virtual machines: on the
// 2-core reference VM about 1 s per 256 MB (each page fault a trip through the
// hypervisor), against ~40 ms with 2 MiB pages (chiaro/core/huge_pages.h, which the
// library's own large images use). chiaro pattern at 8192² touches ~1.6 GB of fresh memory (the guide, its
// quantised copy, the frame's tables, the mask), so the set-up and the writing were mostly
// page faults. This file replaces the program's global operator new (the library's own
// std::vector and Image buffers included; not the Python module's or the studio's, which
// are other programs): a block of kLargeBytes or more is allocated by malloc as before
// (glibc maps such blocks with mmap, untouched) and its whole 2-MiB-aligned inside is
// advised as huge pages (chiaro::advise_huge_pages) before anything writes it. Only speed changes: the same bytes, the
// same frees (operator delete is free(), as libstdc++'s default), peak memory within 2 MiB
// per such block. Where the kernel has no free 2 MiB page at hand it falls back to small
// pages (or, with THP defrag = madvise, compacts first). Sanitizer builds keep their
// runtime's own operator new.
#include <cstdint>
#include <cstdlib>
#include <new>

#include "chiaro/core/huge_pages.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define CHIARO_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define CHIARO_SANITIZED 1
#endif

#if defined(__linux__) && defined(MADV_HUGEPAGE) && !defined(CHIARO_SANITIZED)

namespace {

/// glibc maps a block this large with mmap (its dynamic threshold never exceeds 32 MiB).
constexpr std::size_t kLargeBytes = std::size_t(32) << 20;

void* allocate(std::size_t n) {
  for (;;) {
    if (void* p = std::malloc(n == 0 ? 1 : n)) {
      if (n >= kLargeBytes) chiaro::advise_huge_pages(p, n);
      return p;
    }
    const std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

}  // namespace

void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return allocate(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return allocate(n);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

#endif
