// Dense barycentric codes: the lattice points of the frequency-d barycentric
// refinement (refine.hpp), each numbered exactly once, so that every one of
// the F d^2 / 2 + 2 codes is a distinct direction and any d that fits the
// budget is allowed (the paper's layout needs d = 2^c - 1 and leaves codes
// unused). Encoding and decoding are table-free and O(1) after FIND_FACE
// (at 16 bits and below, batch decodes read a cache of every code's decode,
// and a codec that has batch-encoded many normals encodes by a grid:
// docs/performance.md).
//
// Numbering (the code; specified for other decoders in docs/codes.md,
// section "Dense barycentric codes"), with V0 = F/2 + 2 base vertices and
// E = 3F/2 base edges:
//   [0, V0)                      base vertex c
//   [V0, V0 + E (d-1))           base edge e = r / (d-1), step t = r % (d-1) + 1
//                                (r = c - V0); edges sorted by (p, q), p < q
//                                their vertex indices; weights (d - t) on p, t on q
//   [V0 + E (d-1), F d^2/2 + 2)  face f = r / T, T = (d-1)(d-2)/2, interior
//                                rank s = r % T; s = n (n+1)/2 + (k-1) with
//                                n = (j-1) + (k-1), weights (i, j, k) = (d-2-n,
//                                j, k) on the face's vertices in ascending
//                                index order
// and the direction of weights (i, j, k) on (v0, v1, v2) is
// barycentric_point(face, i, j, k) of refine.hpp: normalize((i v0 + j v1) + k v2).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "normpack/codec.hpp"
#include "normpack/research/polyhedron.hpp"

namespace normpack {

// Number of codes of a dense code of frequency d on F faces: F d^2 / 2 + 2.
std::uint64_t dense_code_count(std::uint64_t base_faces, std::uint64_t d);

// The largest d >= 1 with F d^2 / 2 + 2 <= 2^bits, or nullopt when even
// d = 1 (the base vertices alone) does not fit, or bits is outside [1, 32].
std::optional<std::uint32_t> dense_frequency_for_bits(std::uint64_t base_faces, unsigned bits);

// Rank of an interior lattice point among the (d-1)(d-2)/2 of a face, from
// its weights j, k >= 1 on the second and third canonical vertices:
// n (n+1)/2 + (k-1), n = j + k - 2.
constexpr std::uint64_t dense_interior_rank(std::uint64_t j, std::uint64_t k) {
  const std::uint64_t n = j + k - 2;
  return n * (n + 1) / 2 + (k - 1);
}

// Inverse of dense_interior_rank: (j, k) from the rank, by the closed-form
// inverse of the triangular numbers (a double square root) corrected exactly
// in integers. Exact for every rank below 2^52.
struct InteriorWeights {
  std::uint64_t j, k;
};
InteriorWeights dense_interior_unrank(std::uint64_t rank);

// A dense barycentric codec on `base` with `bits` bits and frequency d
// (default: the largest that fits). Throws std::invalid_argument when d does
// not fit the budget or the base is not a sound polyhedron. error_bound()
// certifies all F d^2 lattice triangles on its first call (certify_barycentric:
// O(F d^2) time, parallel; up to a couple of minutes at 32 bits); it is cached
// after that.
std::unique_ptr<Codec> make_dense_barycentric_codec(Polyhedron base, unsigned bits,
                                                    std::optional<std::uint32_t> d = std::nullopt);

}  // namespace normpack
