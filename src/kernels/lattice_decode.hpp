// The lattice decode: a barycentric lattice point's float direction,
// (w0 v0 + w1 v1) + w2 v2 normalised in float (float_lattice_point, below,
// the scalar reference of both kernels), for the barycentric codec
// (barycentric_decode: the code's face and weights) and the
// dense-barycentric codec (dense_decode: the code's record and weights,
// DenseTables). Kernels: lattice_decode.cpp (block_loops.hpp has the
// contract).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "kernels/barycentric_tables.hpp"
#include "normpack/codec.hpp"

namespace normpack::simd {

// The float decode of a lattice point, the scalar reference of the
// barycentric decode kernels: (w0 v0 + w1 v1) + w2 v2 with the corners as
// floats (corner s, axis a at corners[(3 s + a) * stride]), then
// p * (1 / sqrt(p.p)), each step one IEEE float operation (the library
// builds with -ffp-contract=off). Within 4.001 u / h + u of the exact
// direction, h the distance of the corners' plane from the origin
// (docs/bounds.md).
inline Float3 float_lattice_point(const float w[3], const float* corners, std::size_t stride) {
  float p[3];
  for (std::size_t a = 0; a < 3; ++a)
    p[a] = (w[0] * corners[a * stride] + w[1] * corners[(3 + a) * stride]) + w[2] * corners[(6 + a) * stride];
  const float inv = 1.0f / std::sqrt((p[0] * p[0] + p[1] * p[1]) + p[2] * p[2]);
  return {p[0] * inv, p[1] * inv, p[2] * inv};
}

// float_allowance() of a codec decoding by float_lattice_point, h the least
// distance of its corners' planes from the origin (docs/bounds.md).
inline double float_lattice_allowance(double h) { return kFloatAllowance + 4.001 * 0x1p-24 / h; }

// The dense-barycentric float decode (dense_barycentric_codec.cpp): every
// code names a record, three corners, and three integer weights:
// - base vertex v (code < vertices): record faces + edges + v, corners
//   (v, v, v), weights (d, 0, 0);
// - point t of edge e (code = vertices + e (d - 1) + t - 1): record faces + e,
//   corners (p, q, q) with p < q its vertices, weights (d - t, t, 0);
// - interior point of face f (code = first_face_code + f interior + rank):
//   record f, the canonical corners, weights (d - j - k, j, k), (j, k) the
//   rank's (dense_interior_unrank).
// The kernel needs fewer than 2^21 faces and edges, and either codes() <
// 2^24 and at most 2^21 interior points a face, or (`wide`, a rounded
// conversion more for each division and square root) any 32-bit codes and
// at most 2^29 interior points: its divisions and square root are float
// ones, the divisions corrected, the square root's floor exact below 2^21
// and corrected above (lattice_decode.cpp, DivideSmall, UnrankInterior). The
// codec sets `kernel` only then.
struct DenseTables {
  std::uint32_t vertices = 0, edges = 0, faces = 0, d = 0, interior = 0, first_face_code = 0, codes = 0;
  // Corner s, axis a of record r, rounded to float: records[(3 s + a) * record_stride + r].
  const float* records = nullptr;
  std::uint32_t record_stride = 0;
  // The same corners as 16-byte entries: record r's corner s at
  // corners4 + 2^kCornerRowShift r + 4 s, (x, y, z, 0) (loaded whole, as
  // face_rows are; the last 4 of the 16 floats are padding, read by the
  // AVX-512 kernel's one 64-byte load a record; 64-byte aligned).
  const float* corners4 = nullptr;
  bool kernel = false, wide = false;
};

// Decode `count` codes into float triples (contiguous); invalid codes are
// deferred.
std::size_t barycentric_decode(const BarycentricTables& t, const std::uint32_t* codes, std::size_t count, float* xyz,
                               std::uint32_t* deferred, bool stream);
std::size_t dense_decode(const DenseTables& t, const std::uint32_t* codes, std::size_t count, float* xyz,
                         std::uint32_t* deferred, bool stream);

}  // namespace normpack::simd
