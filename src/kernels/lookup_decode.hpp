// The table lookup decode: a code's float decode is entry `code` of a table
// of every code's floats (lookup_table), made from the codec's own
// directions (to_float3) or its own decode, so the kernel's floats are the
// scalar reference's by construction. Used by the subdivision, table and
// geodesic codecs, the comparison methods (hull_bound_codec.hpp), and the
// decode cache of the lattice and octahedral codecs (decode_cache.hpp).
// Kernel: lookup_decode.cpp (block_loops.hpp has the contract).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "kernels/block_loops.hpp"
#include "normpack/codec.hpp"
#include "util/huge_page_allocator.hpp"

namespace normpack::simd {

// A table of directions as lookup_decode reads it: x, y, z of each as
// floats, then one float of padding, which the last entry's 16-byte copy
// reads. In huge pages where the system has them (huge_page_allocator.hpp):
// at 24 bits the table is 190 MB and every code a random lookup in it.
// `direction(c)` gives entry c's floats, for c < n.
template <class Direction>
HugePageVector<float> lookup_table(std::size_t n, Direction direction) {
  HugePageVector<float> t(3 * n + 1, 0.0f);
  for (std::size_t c = 0; c < n; ++c) {
    const Float3 f = direction(c);
    t[3 * c] = f.x, t[3 * c + 1] = f.y, t[3 * c + 2] = f.z;
  }
  return t;
}

// The same of a codec's directions, rounded to float (to_float3, so the
// default decode_valid's bits).
inline HugePageVector<float> lookup_table(const std::vector<Vec3>& directions) {
  return lookup_table(directions.size(), [&](std::size_t c) { return to_float3(directions[c]); });
}


// The lookup decode: table entry `code` (see lookup_table) for codes below
// `size`, the rest deferred; with `nan_invalid`, also the codes whose entry
// has a NaN x (a table with holes: decode_cache.hpp).
std::size_t lookup_decode(const float* table, std::uint32_t size, const std::uint32_t* codes, std::size_t count,
                          float* xyz, std::uint32_t* deferred, bool stream, bool nan_invalid = false);

// decode_strided of a codec whose decode is one table lookup.
// nan_invalid: as lookup_decode's. Reference: as decode_blocks'.
template <class Reference>
void lookup_decode_blocks(const Reference& codec, const HugePageVector<float>& table, const std::uint32_t* in,
                                 std::size_t count, std::byte* out, std::size_t stride, DecodeReport& report,
                                 bool streaming, bool nan_invalid = false) {
  const auto size = static_cast<std::uint32_t>(table.size() / 3);
  decode_blocks(codec, in, count, out, stride, report, streaming,
                [&](const std::uint32_t* codes, std::size_t n, float* xyz, std::uint32_t* deferred, bool stream) {
                  return lookup_decode(table.data(), size, codes, n, xyz, deferred, stream, nan_invalid);
                });
}

}  // namespace normpack::simd
