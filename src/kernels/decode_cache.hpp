// A batch decoder's table of every code's float decode, for the lattice
// codecs (barycentric, dense-barycentric) and the octahedral ones (whose
// kernel normalises in double) at small budgets, where one
// lookup in a table of at most 2^16 entries (786 KB) is faster than the
// float arithmetic of decode_valid, much faster for the dense-barycentric
// decode, whose codes also take divisions and a rank (docs/performance.md
// has the measurements). The table is made by the
// codec's own batch decode, so its floats are decode_valid's bit for bit
// (tests/kernels/test_simd_lattice.cpp compares every target's kernel with the reference,
// and every code through the table), and the codes themselves still need no
// table: this is a cache, built once per codec, on the first batch large
// enough to pay for it, and freed with the codec.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <mutex>
#include <numeric>
#include <vector>

#include "kernels/lookup_decode.hpp"

namespace normpack {

// The largest code space cached (the table is 12 bytes a code), and the
// least batch that builds or reads the cache: filling it costs about as
// much as decoding 2^16 codes by the kernels, a fraction of a millisecond,
// and smaller batches keep the arithmetic, which needs no memory. 1024: the
// blocks in which the structure-of-arrays and snorm16 decodes go (codec.cpp).
constexpr std::size_t kDecodeCacheMaxCodes = std::size_t{1} << 16;
constexpr std::size_t kDecodeCacheMinBatch = std::size_t{1} << 10;

class DecodeCache {
 public:
  // The table of codes [0, size) in lookup_decode's layout, made on the
  // first call by fill(codes, n, out): the codec's float batch decode of
  // every code into contiguous float3, and a NaN x where a code below
  // `size` is invalid (read with lookup_decode's nan_invalid, which defers
  // it). Thread-safe: concurrent first calls wait for one fill.
  template <class Fill>
  const HugePageVector<float>& table(std::size_t size, Fill fill) const {
    std::call_once(filled_, [&] {
      std::vector<std::uint32_t> codes(size);
      std::iota(codes.begin(), codes.end(), std::uint32_t{0});
      table_.assign(3 * size + 1, 0.0f);
      fill(codes.data(), size, table_.data());
    });
    return table_;
  }

  // A batch decode of `in` through the table of codes [0, size) of a code
  // space with invalid codes: the table is filled by decode(codes, n, out,
  // stride, report, streaming), the codec's float batch decode, and each
  // code codec.is_valid refuses gets a NaN x, which the lookup defers to the
  // codec like a code past the table (so validity costs no pass of its own).
  template <class Reference, class Decode>
  void decode_marking_invalid(const Reference& codec, std::size_t size, const std::uint32_t* in, std::size_t count,
                              std::byte* out, std::size_t stride, DecodeReport& report, bool streaming,
                              Decode decode) const {
    const HugePageVector<float>& t = table(size, [&](const std::uint32_t* codes, std::size_t n, float* xyz) {
      DecodeReport ignored;
      decode(codes, n, reinterpret_cast<std::byte*>(xyz), sizeof(Float3), ignored, false);
      for (std::size_t c = 0; c < n; ++c)
        if (!codec.is_valid(codes[c])) xyz[3 * c] = std::numeric_limits<float>::quiet_NaN();
    });
    simd::lookup_decode_blocks(codec, t, in, count, out, stride, report, streaming, true);
  }

 private:
  mutable std::once_flag filled_;
  mutable HugePageVector<float> table_;
};

}  // namespace normpack
