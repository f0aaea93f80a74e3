// An allocator for large read-mostly tables that the batch kernels index at
// random (the subdivision codec's vertex table: 190 MB at 24 bits). With
// 4 KiB pages nearly every lookup in such a table also misses the TLB and
// waits for a page walk; on Linux, blocks of 4 MiB or more get a mapping of
// their own, aligned to 2 MiB and marked MADV_HUGEPAGE before anything
// touches it, so that the kernel can back it with 2 MiB pages (transparent
// huge pages, where the system enables them; "madvise" is the common
// default). Elsewhere, or if the kernel declines, the memory is ordinary:
// only speed depends on it. Every block, small ones too, is 64-byte
// aligned, which the AVX-512 kernels' whole-line row loads rely on for
// speed (BarycentricTables::face_rows, DenseTables::corners4).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace normpack {

template <class T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr std::size_t kHugePage = std::size_t{2} << 20;
  static constexpr std::size_t kThreshold = std::size_t{4} << 20;

  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    if (n > std::size_t(-1) / sizeof(T) - kHugePage) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    // A fresh mapping: memory the heap has already touched would keep its
    // small pages. Mapped with a huge page of slack, then trimmed to an
    // aligned range.
    if (bytes >= kThreshold) {
      const std::size_t size = rounded(bytes);
      void* m = mmap(nullptr, size + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (m == MAP_FAILED) throw std::bad_alloc();
      const auto at = reinterpret_cast<std::uintptr_t>(m);
      const std::uintptr_t start = (at + kHugePage - 1) / kHugePage * kHugePage;
      if (start > at) munmap(m, start - at);
      if (start + size < at + size + kHugePage) munmap(reinterpret_cast<void*>(start + size), at + kHugePage - start);
      madvise(reinterpret_cast<void*>(start), size, MADV_HUGEPAGE);  // advice only
      return reinterpret_cast<T*>(start);
    }
#endif
    void* p = std::aligned_alloc(64, (bytes + 63) / 64 * 64);
    if (!p) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (n * sizeof(T) >= kThreshold) {
      munmap(p, rounded(n * sizeof(T)));
      return;
    }
#endif
    (void)n;
    std::free(p);
  }

  template <class U>
  bool operator==(const HugePageAllocator<U>&) const noexcept { return true; }

 private:
  static std::size_t rounded(std::size_t bytes) { return (bytes + kHugePage - 1) / kHugePage * kHugePage; }
};

template <class T>
using HugePageVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace normpack
