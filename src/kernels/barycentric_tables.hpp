// The per-base tables that the barycentric kernels read
// (barycentric_encode.hpp, lattice_decode.hpp), filled by
// BarycentricKernelData (codecs/common/barycentric_kernel_data.hpp), and the
// layout of the rows they load whole.
#pragma once

#include <cstddef>
#include <cstdint>

namespace normpack::simd {

// Strides, as powers of two floats, of the per-face and per-record rows the
// kernels load whole (BarycentricTables::face_rows, DenseTables::corners4),
// and where a face's corner rows start in its face rows: each group of three
// rows at the start of a 64-byte line, which AVX-512 loads at once.
constexpr int kFaceRowShift = 5, kCornerRowShift = 4;
constexpr std::size_t kFaceCornerRows = 16;
static_assert(kFaceCornerRows % 16 == 0 && kFaceCornerRows + 16 <= (std::size_t{1} << kFaceRowShift),
              "each group of rows must start a 64-byte line and have 16 floats of its record after it");

struct BarycentricTables {
  std::int32_t resolution = 0;  // CubeGrid
  const std::uint32_t* offsets = nullptr;
  const std::uint32_t* items = nullptr;  // candidate base faces per cell
  const double* locate = nullptr;   // per face: e0, e1, e2 of FaceLocator (9 doubles)
  const double* weights = nullptr;  // per face: the three canonical weight vectors (9 doubles)
  const double* corners = nullptr;  // per face: canonical vertices v0, v1, v2 (9 doubles)
  const std::uint32_t* owners = nullptr;  // per face: 7 entries owner | p0 << 24 | p1 << 26
  std::uint32_t faces = 0, coord_bits = 0, d = 0;
  // The float filter (barycentric_encode.cpp): locate, weights and corners rounded
  // to float, the largest |weight vector|, and the error bounds of the
  // nearest-point test (below), in units of u = 2^-24.
  // Null when the filter does not apply (the double kernel runs instead).
  // columns: 18 per-face quantities, column q at columns + q * column_stride
  // (at least 64 entries, zero-padded): the canonical weight vectors
  // (q = 3 s + axis), then the canonical corners (9 + 3 s + axis).
  // cell_words: per grid cell, offset << 4 | count of its face list in
  // filter_items, the same faces as `items` but likeliest first; when
  // first_face_in_word (offsets below 2^16, at most 2^12 faces), the list's
  // first face as well, in bits 20 to 31.
  const float* columns = nullptr;
  std::uint32_t column_stride = 0;
  const std::uint32_t* cell_words = nullptr;
  bool first_face_in_word = false;
  const std::uint32_t* filter_items = nullptr;
  // The canonical corners rounded to float, as columns like `columns` (the
  // same memory; set even where the filter does not apply): decode reads
  // corner s, axis a at float_corners + (3 s + a) * column_stride.
  const float* float_corners = nullptr;
  // The same per-face floats as 16-byte rows (x, y, z, 0), for targets that
  // load a lane's rows whole instead of gathering: face f's weight vector s
  // at face_rows + 2^kFaceRowShift f + 4 s, its corner s kFaceCornerRows
  // floats further (floats 12 to 15 and 28 to 31 are padding, which the
  // AVX-512 kernels read too: each group of three rows is one 64-byte
  // load; 64-byte aligned).
  const float* face_rows = nullptr;
  float weight_norm_max = 0;
  // The encoder's nearest-point test compares squared sines |n x p|^2 /
  // |p|^2 of unnormalised float lattice points p: each sine is off by at
  // most sine_delta_u u + sine_rel_u u sin / 3 (barycentric_kernel_data.hpp).
  float sine_delta_u = 0, sine_rel_u = 0;
  // Dense numbering (dense_barycentric_codec.cpp), where dense_interior > 0
  // and every code and raw code is below 2^31: the 32-bit encode kernels
  // then write a face's interior point as dense_first_face_code + f
  // dense_interior + its rank, and any other point as its raw code face <<
  // 2c | w0 << c | w1 (identity owners) with bit 31 set, for the codec to
  // number (the double kernel marks every lane so).
  std::uint32_t dense_first_face_code = 0, dense_interior = 0;
};

// The dense-barycentric float decode (dense_barycentric_codec.cpp): every
// code names a record, three corners, and three integer weights:
// - base vertex v (code < vertices): record faces + edges + v, corners
//   (v, v, v), weights (d, 0, 0);
// - point t of edge e (code = vertices + e (d - 1) + t - 1): record faces + e,
//   corners (p, q, q) with p < q its vertices, weights (d - t, t, 0);
// - interior point of face f (code = first_face_code + f interior + rank):

}  // namespace normpack::simd
