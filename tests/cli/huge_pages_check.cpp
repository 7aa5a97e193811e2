// cli/huge_pages.cpp, the photic executable's operator new and delete, in a test binary of
// its own (it replaces them for the whole program): big blocks 2 MB-aligned, freed ones kept
// for the next request of the same rounded size only while keepFreedBlocks(true) holds, at
// most 16 of them and 128 MB in all, the oldest given back first; the aligned forms give the
// same blocks; requests that cannot be met still throw std::bad_alloc; releaseFreedHeap() gives
// freed heap memory back only when there is much of it.
#include <gtest/gtest.h>
#include <malloc.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

#include "cli/huge_pages.h"

namespace {

constexpr size_t kMB = size_t(1) << 20;

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define PHOTIC_SKIP_UNDER_SANITIZERS() GTEST_SKIP() << "the sanitizer's own operator new is in use"
#else
#define PHOTIC_SKIP_UNDER_SANITIZERS() (void)0
#endif

TEST(HugePages, BigBlocksAreAlignedToHugePages) {
  PHOTIC_SKIP_UNDER_SANITIZERS();
  for (size_t n : {4 * kMB, 4 * kMB + 1, 13 * kMB + 7}) {
    void* p = ::operator new(n);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(p) % (2 * kMB), 0u) << n;
    std::memset(p, 0x5A, n);  // all of it is ours
    ::operator delete(p, n);
  }
  // A vector's storage is such a block too.
  std::vector<float> v(2 * kMB);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(v.data()) % (2 * kMB), 0u);
  // From 1 MB, whatever whole huge pages hold to spare: 1 MB (rounded up to 2 MB), 2 MB, just
  // under 3 MB, and an array of 513 k 8-byte values (3.9 MB).
  for (size_t n : {kMB, kMB + 1, 2 * kMB, 3 * kMB - 5, size_t(513375) * 8, 4 * kMB - 1}) {
    void* p = ::operator new(n);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(p) % (2 * kMB), 0u) << n;
    std::memset(p, 0x5A, n);
    ::operator delete(p, n);
  }
}

TEST(HugePages, SmallBlocksAreMallocs) {
  PHOTIC_SKIP_UNDER_SANITIZERS();
  // Below 1 MB: malloc's blocks, not aligned to huge pages (with eight of them, one at least
  // is not by chance).
  const size_t n = kMB - 4096;
  std::vector<void*> blocks;
  bool allAligned = true;
  for (int i = 0; i < 8; ++i) {
    blocks.push_back(::operator new(n));
    allAligned = allAligned && reinterpret_cast<uintptr_t>(blocks.back()) % (2 * kMB) == 0;
  }
  EXPECT_FALSE(allAligned);
  for (void* p : blocks) ::operator delete(p, n);
}

TEST(HugePages, FreedBlocksServeTheNextRequestOfTheSameSizeWhileKept) {
  PHOTIC_SKIP_UNDER_SANITIZERS();
  photic::keepFreedBlocks(true);
  const size_t n = 6 * kMB - 1000;
  auto* p = static_cast<unsigned char*>(::operator new(n));
  std::memset(p, 0xAB, n);
  ::operator delete(p, n);
  // 6 MB rounds to the same 6 MB: the kept block, as it was left.
  auto* q = static_cast<unsigned char*>(::operator new(6 * kMB));
  EXPECT_EQ(q, p);
  EXPECT_EQ(q[0], 0xAB);
  EXPECT_EQ(q[n - 1], 0xAB);
  // Another size does not take it.
  ::operator delete(q, 6 * kMB);
  void* r = ::operator new(10 * kMB);
  EXPECT_NE(r, static_cast<void*>(q));
  ::operator delete(r, 10 * kMB);
  photic::keepFreedBlocks(false);
}

TEST(HugePages, AtMostSixteenBlocksAndTheNewestKept) {
  PHOTIC_SKIP_UNDER_SANITIZERS();
  photic::keepFreedBlocks(false);  // none kept from before
  photic::keepFreedBlocks(true);
  const size_t n = 4 * kMB;
  std::vector<void*> blocks;
  for (int i = 0; i < 17; ++i) blocks.push_back(::operator new(n));
  for (void* p : blocks) ::operator delete(p, n);
  // The last 16 freed come back (the first was given back to malloc when the 17th came).
  std::vector<void*> again;
  for (int i = 0; i < 16; ++i) again.push_back(::operator new(n));
  std::vector<void*> newest(blocks.begin() + 1, blocks.end());
  std::sort(newest.begin(), newest.end());
  std::vector<void*> got = again;
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, newest);
  for (void* p : again) ::operator delete(p, n);
  photic::keepFreedBlocks(false);
}

TEST(HugePages, AtMost128MegabytesKept) {
  PHOTIC_SKIP_UNDER_SANITIZERS();
  photic::keepFreedBlocks(false);
  photic::keepFreedBlocks(true);
  const size_t n = 60 * kMB;  // not touched: address space only
  void* a = ::operator new(n);
  void* b = ::operator new(n);
  void* c = ::operator new(n);
  ::operator delete(a, n);
  ::operator delete(b, n);
  ::operator delete(c, n);  // 180 MB: a goes back
  void* x = ::operator new(n);
  void* y = ::operator new(n);
  EXPECT_TRUE((x == c && y == b) || (x == b && y == c));
  ::operator delete(x, n);
  ::operator delete(y, n);
  // A block bigger than all that may be kept is not kept, and takes none of the others' room.
  void* huge = ::operator new(200 * kMB);
  ::operator delete(huge, 200 * kMB);
  void* x2 = ::operator new(n);
  void* y2 = ::operator new(n);
  EXPECT_TRUE((x2 == x && y2 == y) || (x2 == y && y2 == x));
  ::operator delete(x2, n);
  ::operator delete(y2, n);
  photic::keepFreedBlocks(false);
}

TEST(HugePages, RequestsThatCannotBeMetThrow) {
  PHOTIC_SKIP_UNDER_SANITIZERS();
  const size_t impossible = SIZE_MAX / 2;
  EXPECT_THROW(static_cast<void>(::operator new(impossible)), std::bad_alloc);
  EXPECT_EQ(::operator new(impossible, std::nothrow), nullptr);
  // Small requests are malloc's, zero bytes included.
  void* p = ::operator new(0);
  EXPECT_NE(p, nullptr);
  ::operator delete(p);
}

// Types aligned beyond malloc's (WalkCell is alignas(32)) come by the aligned operator new:
// their big blocks are the same 2 MB-aligned ones, kept while keepFreedBlocks(true) holds;
// small ones have the alignment asked for, and so do big ones aligned beyond 2 MB.
TEST(HugePages, AlignedTypesGetTheSameBlocks) {
  PHOTIC_SKIP_UNDER_SANITIZERS();
  struct alignas(32) Cell {
    unsigned word[8];
  };
  std::vector<Cell> cells(200000);  // 6.4 MB
  EXPECT_EQ(reinterpret_cast<uintptr_t>(cells.data()) % (2 * kMB), 0u);
  photic::keepFreedBlocks(false);
  photic::keepFreedBlocks(true);
  const std::align_val_t a32{32};
  void* p = ::operator new(6 * kMB, a32);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(p) % (2 * kMB), 0u);
  ::operator delete(p, 6 * kMB, a32);
  void* q = ::operator new(6 * kMB);  // the same rounded size: the kept block
  EXPECT_EQ(q, p);
  ::operator delete(q, 6 * kMB);
  photic::keepFreedBlocks(false);
  for (size_t align : {size_t(32), size_t(64), size_t(4096)})
    for (size_t n : {size_t(1), size_t(100), size_t(3) * kMB}) {
      void* r = ::operator new(n, std::align_val_t(align));
      EXPECT_EQ(reinterpret_cast<uintptr_t>(r) % align, 0u) << n << " aligned to " << align;
      std::memset(r, 0x3C, n);
      ::operator delete(r, n, std::align_val_t(align));
    }
  void* big = ::operator new(5 * kMB, std::align_val_t(4 * kMB));
  EXPECT_EQ(reinterpret_cast<uintptr_t>(big) % (4 * kMB), 0u);
  ::operator delete(big, std::align_val_t(4 * kMB));
  EXPECT_THROW(static_cast<void>(::operator new(SIZE_MAX / 2, a32)), std::bad_alloc);
  EXPECT_EQ(::operator new(SIZE_MAX / 2, a32, std::nothrow), nullptr);
}

// n bytes in small heap blocks (4 kB each, below every mapping threshold), touched, then freed
// in the order they came, so that they merge back into one free stretch of the heap.
void touchAndFree(size_t n, std::vector<char*>& keep) {
  std::vector<char*> blocks;
  for (size_t done = 0; done < n; done += 4096) {
    blocks.push_back(static_cast<char*>(std::malloc(4096)));
    std::memset(blocks.back(), 0x11, 4096);
  }
  // One small block kept past them, so that they are not the heap's top (which free trims
  // past a threshold of its own).
  keep.push_back(static_cast<char*>(std::malloc(64)));
  for (char* b : blocks) std::free(b);
}

TEST(HugePages, AFewMegabytesOfFreedHeapStayForTheFrames) {
  PHOTIC_SKIP_UNDER_SANITIZERS();
  photic::tuneMalloc();  // as main does
  // ctest runs each test in a process of its own; in one process with the others, their freed
  // blocks may already be more than the few MB this is about.
  if (mallinfo2().fordblks > 8 * kMB) GTEST_SKIP() << "the heap holds other tests' freed blocks";
  std::vector<char*> keep;
  touchAndFree(4 * kMB, keep);
  const double before = photic::residentBytes();
  EXPECT_FALSE(photic::releaseFreedHeap());
  // Still resident: the next blocks need no page faults.
  EXPECT_GE(photic::residentBytes() + double(kMB), before);
  for (char* b : keep) std::free(b);
}

TEST(HugePages, MuchFreedHeapGoesBackToTheSystem) {
  PHOTIC_SKIP_UNDER_SANITIZERS();
  photic::tuneMalloc();
  std::vector<char*> keep;
  touchAndFree(64 * kMB, keep);
  const double before = photic::residentBytes();
  EXPECT_TRUE(photic::releaseFreedHeap());
  EXPECT_LE(photic::residentBytes() + double(48 * kMB), before)
      << before << " bytes resident before the release";
  for (char* b : keep) std::free(b);
}

}  // namespace
