// The photic executable's operator new and delete: blocks of 1 MB and more (a mesh's arrays,
// the file bytes a loader parses and its per-cell arrays, a frame's layers and raster; big())
// come 2 MB-aligned, rounded up to whole huge pages, and advised for transparent huge pages
// (madvise MADV_HUGEPAGE); the rest are malloc's as before. Where the kernel's THP mode is
// "madvise" (as on the machine of docs/performance.md) only advised memory gets huge pages,
// and there the first touch of a 4 KB page costs about 8-11 us, of a 2 MB one about 90 us
// (0.18 us per 4 KB): 64 MB took 177-183 ms to fill the first time, 7-9 ms in huge pages. So
// even a block of 1 MB, which a huge page holds with 1 MB to spare, is filled 10x faster
// that way (docs/performance.md item 44). In mode "always" the advice changes nothing, in
// "never" it is ignored. The aligned forms (types aligned beyond 16 bytes) get the same
// blocks.
//
// While keepFreedBlocks(true) holds, a big block freed is kept (up to kKeptBlocks of them,
// kKeptBytes in all) for the next request of the same rounded size, so that a frame's layers
// serve the next frame's instead of going back to the kernel and being faulted in (a huge
// page zeroed at a time) again.
// Every block is malloc's (aligned_alloc), so free releases it whoever frees it. Not under
// AddressSanitizer or ThreadSanitizer, which bring their own operator new.
#include "cli/huge_pages.h"

#include <malloc.h>
#include <sys/mman.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <new>
#include <string>
#include <type_traits>

#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)

namespace {

constexpr std::size_t kHugePage = std::size_t(2) << 20;
constexpr std::size_t kHugeFrom = std::size_t(4) << 20;
constexpr std::size_t kBigFrom = std::size_t(1) << 20;  // big()
constexpr int kKeptBlocks = 16;
constexpr std::size_t kKeptBytes = std::size_t(128) << 20;

std::size_t rounded(std::size_t n) { return (n + kHugePage - 1) & ~(kHugePage - 1); }

// Whether a block of n bytes comes in huge pages: from 1 MB. A 1 MB block rounded up to 2 MB
// costs a huge page's zeroing (about 90 us) where its 256 pages of 4 KB cost 2 ms to fault
// in, and at most 1 MB of memory more while it lives; from 256 kB the peak memory of a small
// mesh's render rose by a quarter for no time gained (docs/performance.md item 44).
bool big(std::size_t n) { return n >= kBigFrom; }

// The freed big blocks kept, oldest first. A plain array under a mutex that is constant-
// initialised: usable from the first allocation in the process to the last.
struct Kept {
  std::mutex mutex;
  void* block[kKeptBlocks] = {};
  std::size_t size[kKeptBlocks] = {};
  int count = 0;
  std::size_t bytes = 0;
  bool on = false;

  void* take(std::size_t size) {
    std::lock_guard<std::mutex> lock(mutex);
    for (int i = count - 1; i >= 0; --i)
      if (this->size[i] == size) {
        void* p = block[i];
        bytes -= size;
        for (int j = i; j + 1 < count; ++j) {
          block[j] = block[j + 1];
          this->size[j] = this->size[j + 1];
        }
        --count;
        return p;
      }
    return nullptr;
  }
  void setOn(bool keep) {
    void* all[kKeptBlocks];
    int n = 0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      on = keep;
      if (keep) return;
      for (; n < count; ++n) all[n] = block[n];
      count = 0;
      bytes = 0;
    }
    for (int i = 0; i < n; ++i) std::free(all[i]);
  }
  void keep(void* p, std::size_t size) {
    void* evicted[kKeptBlocks];
    int n = 0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      // Room made by the oldest, for a block that may be kept at all.
      while (on && size <= kKeptBytes && count > 0 && (count == kKeptBlocks || bytes + size > kKeptBytes)) {
        evicted[n++] = block[0];
        bytes -= this->size[0];
        for (int j = 0; j + 1 < count; ++j) {
          block[j] = block[j + 1];
          this->size[j] = this->size[j + 1];
        }
        --count;
      }
      if (on && size <= kKeptBytes) {
        block[count] = p;
        this->size[count] = size;
        ++count;
        bytes += size;
        p = nullptr;
      }
    }
    for (int i = 0; i < n; ++i) std::free(evicted[i]);
    std::free(p);
  }
};
Kept kept;
static_assert(std::is_trivially_destructible_v<Kept>, "kept must outlive every operator delete at exit");

// A block of n bytes aligned to align: a big one in huge pages (2 MB-aligned, so any alignment
// up to that holds: alignas(32) in WalkCell, the walk's records, 48 MB of them for torus64);
// otherwise malloc's, or aligned_alloc's for an alignment beyond malloc's.
void* allocate(std::size_t n, std::size_t align) noexcept {
  if (big(n) && align <= kHugePage) {
    if (n > SIZE_MAX - kHugePage) return nullptr;
    const std::size_t size = rounded(n);
    if (void* p = kept.take(size)) return p;
    void* p = std::aligned_alloc(kHugePage, size);
    if (p) madvise(p, size, MADV_HUGEPAGE);  // advice only: where it fails, 4 KB pages as before
    return p;
  }
  if (align <= alignof(std::max_align_t)) return std::malloc(n ? n : 1);
  if (n > SIZE_MAX - align) return nullptr;
  return std::aligned_alloc(align, (std::max<std::size_t>(n, 1) + align - 1) & ~(align - 1));
}

void* allocateOrThrow(std::size_t n, std::size_t align = alignof(std::max_align_t)) {
  for (;;) {
    if (void* p = allocate(n, align)) return p;
    std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}

void* allocateOrNull(std::size_t n, std::size_t align = alignof(std::max_align_t)) noexcept {
  try {
    return allocateOrThrow(n, align);
  } catch (...) {
    return nullptr;
  }
}

// A block of n bytes aligned to align (as asked of operator new): a big one is kept for reuse.
void release(void* p, std::size_t n, std::size_t align = alignof(std::max_align_t)) noexcept {
  if (p && big(n) && align <= kHugePage) {
    kept.keep(p, rounded(n));
    return;
  }
  std::free(p);
}

}  // namespace

void* operator new(std::size_t n) { return allocateOrThrow(n); }
void* operator new[](std::size_t n) { return allocateOrThrow(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return allocateOrNull(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return allocateOrNull(n); }
// Without the size, a block cannot be kept: freed.
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::size_t n) noexcept { release(p, n); }
void operator delete[](void* p, std::size_t n) noexcept { release(p, n); }
void* operator new(std::size_t n, std::align_val_t a) { return allocateOrThrow(n, std::size_t(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return allocateOrThrow(n, std::size_t(a)); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocateOrNull(n, std::size_t(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocateOrNull(n, std::size_t(a));
}
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::size_t n, std::align_val_t a) noexcept {
  release(p, n, std::size_t(a));
}
void operator delete[](void* p, std::size_t n, std::align_val_t a) noexcept {
  release(p, n, std::size_t(a));
}

void photic::keepFreedBlocks(bool on) { kept.setOn(on); }

// The other blocks (below kHugeFrom) from malloc's heaps, not each in its own mapping (the big
// ones among them 2 MB-aligned, as above), and freed heap memory kept up to kKeptBytes:
// glibc's default maps blocks from 128 kB (a threshold it raises as mapped blocks are freed)
// and returns the pages of each when it is freed, so that the next block of that size is
// faulted in again, 4 kB at a time (about 9 us a page on the machine of docs/performance.md).
// A loader's buffers and a frame's rasters are such blocks: opening the torso's .vtu and
// rendering it took 6,400 page faults, 3,800 with this (docs/performance.md item 37). Blocks
// of kHugeFrom and more are still mapped (the threshold is below them), and
// releaseFreedHeap() returns what loading freed when it is much. Not under the sanitizers,
// whose allocators ignore malloc's settings.
void photic::tuneMalloc() {
  mallopt(M_MMAP_THRESHOLD, int(kHugeFrom - 1));
  mallopt(M_TRIM_THRESHOLD, int(kKeptBytes));
}

// What a scene's load and preparation leave freed on malloc's heaps: 3.4-4.7 MB after the
// .vtu of the torso, Blunt Fin, Oxygen Post and torus64 (their big buffers are mapped blocks,
// unmapped when freed), 15 MB after implicit_tangle's build, 27 MB after tetgen_bumpy's.
// Trimming a few MB made a fresh process's first frame fault them in again, in the threads'
// arenas too: 3-4 % of the torso's and Oxygen Post's frame (docs/performance.md item 59).
// More than kKeptHeap (a parser's or a builder's many small blocks) still goes back.
bool photic::releaseFreedHeap() {
  constexpr std::size_t kKeptHeap = std::size_t(16) << 20;
  if (mallinfo2().fordblks <= kKeptHeap) return false;
  malloc_trim(0);
  return true;
}

#else

void photic::keepFreedBlocks(bool) {}
void photic::tuneMalloc() {}
bool photic::releaseFreedHeap() {
  malloc_trim(0);
  return true;
}

#endif

double photic::residentBytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) * 1024.0;
  return 0.0;
}
