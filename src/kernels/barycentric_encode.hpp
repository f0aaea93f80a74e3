// The barycentric encode: the nearest lattice point of the input's face
// (FIND_FACE, the floors of the scaled weights, the nearest of the lattice
// triangle's 1 to 3 points, canonical_code), for the barycentric and
// dense-barycentric codecs. Two kernels (barycentric_encode.cpp): a float
// filter, every decision the reference's or deferred, and a double kernel
// that repeats the reference's operations, for what the filter defers and
// for lattices it does not take. The scalar reference is
// BarycentricCodec::encode_unit (codecs/paper/barycentric_codec.cpp; the
// dense codec's encode_unit numbers its codes, dense_barycentric_codec.cpp).
// block_loops.hpp has the contract.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/barycentric_tables.hpp"

namespace normpack::simd {

// Finest barycentric lattice the float encode filter takes: its floor
// margins grow with d, and beyond, the lanes it defers would cost more in
// the double kernel than it saves. At d = 8191 (covering-34 at 32 bits) it
// defers a quarter of random normals and still encodes faster than the
// double kernel alone (docs/performance.md); finer lattices are unmeasured.
constexpr std::uint32_t kFloatFilterMaxD = 1u << 13;

// Encode `count` float triples (x, y, z interleaved, contiguous): the float
// filter where it applies, then the double kernel on what it defers.
std::size_t barycentric_encode(const BarycentricTables& t, const float* xyz, std::size_t count, std::uint32_t* out,
                               std::uint32_t* deferred);
// The same, its codes owner << 2c | w << c | w' as 64-bit integers: for the
// dense codec's lattices whose faces and weights need more than 32 bits
// (face bits + 2c up to 53).
std::size_t barycentric_encode64(const BarycentricTables& t, const float* xyz, std::size_t count, std::uint64_t* out,
                                 std::uint32_t* deferred);

}  // namespace normpack::simd
