// Large buffers backed by 2 MiB pages where the kernel allows it. On the
// virtual machines normpack runs on, first touching a 4 KiB page costs a
// trap into the hypervisor: a 250 MB buffer takes about a second of page
// faults, against a few hundredths with transparent huge pages (madvise
// mode, the common default, needs the advice given per range). Only speed
// depends on it: where the advice is refused, memory is ordinary.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace normpack::util {

// Advises huge pages for the 2 MiB-aligned part of [p, p + bytes), before
// it is first touched. Ranges under 4 MiB are left alone.
inline void advise_huge_pages(const void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  if (bytes < 2 * kHuge) return;
  const auto begin = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (end > begin) (void)::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

// v.reserve(n), the new storage advised as above: for a vector about to be
// filled (resize, insert) up to n elements.
template <class T, class A>
void reserve_huge(std::vector<T, A>& v, std::size_t n) {
  if (n <= v.capacity()) return;
  // New storage advised before the elements move into it, so that they land
  // on huge pages too.
  std::vector<T, A> grown;
  grown.reserve(n);
  advise_huge_pages(grown.data(), grown.capacity() * sizeof(T));
  grown.insert(grown.end(), std::make_move_iterator(v.begin()), std::make_move_iterator(v.end()));
  v.swap(grown);
}

// A vector of n value-initialized elements in advised storage.
template <class T>
std::vector<T> huge_vector(std::size_t n) {
  std::vector<T> v;
  reserve_huge(v, n);
  v.resize(n);
  return v;
}

}  // namespace normpack::util
