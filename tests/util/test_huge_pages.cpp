// HugePageAllocator: large blocks come from their own 2 MiB-aligned
// mapping, small ones from the heap, 64-byte aligned; both keep what is
// written into them through growth and copies, and are returned whole
// (the sanitizer build checks the heap side for leaks and overruns).
#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>

#include "util/huge_page_allocator.hpp"

using normpack::HugePageAllocator;
using normpack::HugePageVector;

namespace {

std::uintptr_t address(const void* p) { return reinterpret_cast<std::uintptr_t>(p); }

TEST(HugePageAllocator, LargeBlocksAreHugePageAlignedAndHoldTheirData) {
  const std::size_t n = HugePageAllocator<std::uint32_t>::kThreshold / sizeof(std::uint32_t) + 12345;
  HugePageVector<std::uint32_t> v(n);
  EXPECT_EQ(address(v.data()) % HugePageAllocator<std::uint32_t>::kHugePage, 0u);
  std::iota(v.begin(), v.end(), 7u);
  v.resize(3 * n);  // a second mapping, the first one's contents moved into it
  EXPECT_EQ(address(v.data()) % HugePageAllocator<std::uint32_t>::kHugePage, 0u);
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(v[i], 7u + i) << "at " << i;
  for (std::size_t i = n; i < 3 * n; ++i) ASSERT_EQ(v[i], 0u) << "at " << i;
  const HugePageVector<std::uint32_t> copy = v;
  EXPECT_EQ(copy, v);
}

TEST(HugePageAllocator, SmallBlocksAreCacheLineAligned) {
  for (std::size_t n : {1u, 3u, 1000u, 100000u}) {
    HugePageVector<float> v(n, 1.5f);
    EXPECT_EQ(address(v.data()) % 64, 0u) << n;
    float sum = 0;
    for (float x : v) sum += x;
    EXPECT_EQ(sum, 1.5f * static_cast<float>(n));
  }
}

TEST(HugePageAllocator, RefusesSizesThatOverflow) {
  HugePageAllocator<double> a;
  EXPECT_THROW((void)a.allocate(std::size_t(-1) / sizeof(double)), std::bad_array_new_length);
}

}  // namespace
