// The octahedral encode and decode of the two octahedral methods
// (codecs/comparison/octahedral_codec.cpp, octahedral_precise_codec.cpp;
// the grid and code layout in octahedral_map.hpp), compiled for every
// Highway target and chosen at run time, on the contract of block_loops.hpp: lane by lane the scalar
// reference's result (codes and decoded floats bit for bit, on every
// target), what a kernel cannot decide listed in `deferred` (ascending) for
// the caller to run through the reference.
// - Encode: a float filter (its primitives in simd_primitives-inl.h). The grid coordinates
//   s * fx, s * fy are computed in float within 6.01 u s of their exact
//   values; a lane is kept where that cannot move the reference's rounding
//   (plain) or floor (precise), and, for precise, where the float chords
//   show the nearest of the four candidates clearly.
//   What the filter defers goes through a double kernel that repeats the
//   reference's operations (4 lanes on AVX2), before the scalar reference.
// - Decode: the reference's double operations repeated (4 lanes on AVX2,
//   8 on AVX-512): the fold in integers, then an exact sum of squares, one
//   square root, one division and three products, rounded to float.
#pragma once

#include <cstddef>
#include <cstdint>

namespace normpack::simd {

// `k`: bits per component, 2 to 16 (octahedral::Grid::k).
// `precise`: the four-candidate encoder of octahedral-precise, else the
// rounding of octahedral.
// The float filter, then the double kernel on what it defers (when 16 or
// more: fewer cost less in the scalar reference than a second pass); left
// for the caller are inputs with no direction, the double kernel's tails
// shorter than one vector, and those few.
std::size_t octahedral_encode(unsigned k, bool precise, const float* xyz, std::size_t count, std::uint32_t* out,
                              std::uint32_t* deferred);
// Each kernel alone (for tests): the float filter, and the double kernel,
// which defers only inputs with no direction and the tail.
std::size_t octahedral_encode_float(unsigned k, bool precise, const float* xyz, std::size_t count,
                                    std::uint32_t* out, std::uint32_t* deferred);
std::size_t octahedral_encode_double(unsigned k, bool precise, const float* xyz, std::size_t count,
                                     std::uint32_t* out, std::uint32_t* deferred);
// Invalid codes are deferred.
std::size_t octahedral_decode(unsigned k, const std::uint32_t* codes, std::size_t count, float* xyz,
                              std::uint32_t* deferred);

}  // namespace normpack::simd
