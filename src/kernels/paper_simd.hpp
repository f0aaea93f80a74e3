// SIMD batch kernels of the paper's two codecs, and the dense-barycentric
// decode (paper_simd.cpp), compiled for every x86 target Highway knows
// (SSSE3, SSE4, AVX2, AVX-512, ...) and chosen at run time. Each kernel
// gives, lane by lane, its codec's scalar reference's result (encode_unit,
// decode_valid): either by repeating its
// operations in the same order, with no FMA contraction (the library builds
// with -ffp-contract=off), or by deciding in float and deferring every lane
// whose decision rounding could have changed. Codes and decoded floats are
// bit-identical on every target (tests/test_simd.cpp).
//
// A kernel handles what it can and lists the rest in `deferred` (ascending
// indices, at most `count`), which the caller runs through the scalar
// reference: invalid inputs or codes, the rare rounding fallbacks, and the
// tail shorter than one vector. Its outputs at deferred indices are
// unspecified.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "util/huge_page_allocator.hpp"
#include "codecs/codec_core.hpp"

namespace normpack::simd {

struct SubdivisionTables {
  const float* floats = nullptr;  // the vertices as floats, x, y, z each, one float of padding after (lookup_table)
  std::int32_t resolution = 0;  // CubeGrid
  const std::uint32_t* offsets = nullptr;
  const std::uint32_t* items = nullptr;  // candidate vertices per cell
  // When every list fits, the lists also as fixed slots: kSlots x (x, y, z,
  // index bits) per cell, one 64-byte line, unused slots at (4, 4, 4) (never
  // nearest); a cell whose list does not fit has NaN for slot 0's x and its
  // lanes go to the reference.
  const float* slots = nullptr;
  // What the exact squared chords of the nearest and the second must differ
  // by, beyond the float error, for a lane to be kept (ClearlyNearer's slack).
  float tie_slack = 1e-14f;
};
constexpr int kSlots = 4;
// Finest barycentric lattice the float encode filter takes: its floor
// margins grow with d, and beyond, the lanes it defers would cost more in
// the double kernel than it saves. At d = 8191 (covering-34 at 32 bits) it
// defers a quarter of random normals and still encodes 1.6x as fast as the
// double kernel alone (Zen 3, AVX2, `BM_Encode/barycentric_covering34_32/1`,
// 17.9 -> 28.7 M/s); finer lattices are unmeasured.
constexpr std::uint32_t kFloatFilterMaxD = 1u << 13;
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
  // The float filter (paper_simd.cpp): locate, weights and corners rounded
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
//   record f, the canonical corners, weights (d - j - k, j, k), (j, k) the
//   rank's (dense_interior_unrank).
// The kernel needs fewer than 2^21 faces and edges, and either codes() <
// 2^24 and at most 2^21 interior points a face, or (`wide`, a rounded
// conversion more for each division and square root) any 32-bit codes and
// at most 2^29 interior points: its divisions and square root are float
// ones, the divisions corrected, the square root's floor exact below 2^21
// and corrected above (paper_simd.cpp, DivideSmall, UnrankInterior). The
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

// Encode `count` float triples (x, y, z interleaved, contiguous).
std::size_t subdivision_encode(const SubdivisionTables& t, const float* xyz, std::size_t count, std::uint32_t* out,
                               std::uint32_t* deferred);
std::size_t barycentric_encode(const BarycentricTables& t, const float* xyz, std::size_t count, std::uint32_t* out,
                               std::uint32_t* deferred);
// The same, its codes owner << 2c | w << c | w' as 64-bit integers: for the
// dense codec's lattices whose faces and weights need more than 32 bits
// (face bits + 2c up to 53).
std::size_t barycentric_encode64(const BarycentricTables& t, const float* xyz, std::size_t count, std::uint64_t* out,
                                 std::uint32_t* deferred);
// Decode `count` codes into float triples (contiguous). `stream`: write
// with non-temporal stores where the target has them and xyz is 64-byte
// aligned (fenced before returning, so that the output is visible to other
// threads as usual).
// The lookup decode: table entry `code` (see lookup_table) for codes below
// `size`, the rest deferred; with `nan_invalid`, also the codes whose entry
// has a NaN x (a table with holes: decode_cache.hpp).
std::size_t lookup_decode(const float* table, std::uint32_t size, const std::uint32_t* codes, std::size_t count,
                          float* xyz, std::uint32_t* deferred, bool stream, bool nan_invalid = false);
std::size_t barycentric_decode(const BarycentricTables& t, const std::uint32_t* codes, std::size_t count, float* xyz,
                               std::uint32_t* deferred, bool stream);
std::size_t dense_decode(const DenseTables& t, const std::uint32_t* codes, std::size_t count, float* xyz,
                         std::uint32_t* deferred, bool stream);

// For tests and benchmarks: the targets this binary holds that this CPU runs,
// their names, and forcing one (0: back to the best).
std::vector<std::int64_t> compiled_targets();
std::string target_name(std::int64_t target);
void force_target(std::int64_t target);
std::string current_target_name();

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

// ---- the block loops shared by the codecs ------------------------------------

constexpr std::size_t kBlock = 1024;

// Runs the lanes a kernel deferred (deferred[0, k), ascending indices into
// xyz) through `exact`, a kernel of the same signature that defers fewer,
// writing its codes into out; returns what it defers in turn, left in
// deferred (ascending). The gathered lanes are padded with copies of the
// last one to a multiple of kPad (the most lanes of any x86 target; on a
// wider one a tail would reach the reference: slower, the same codes), as a
// kernel leaves a partial vector at its end to the scalar reference, which
// costs about three times a lane of the double kernel (at 24 bits the
// tails were 4% of the deferred lanes).
template <class Code, class Kernel>
std::size_t rerun_deferred(const float* xyz, Code* out, std::uint32_t* deferred, std::size_t k, Kernel exact) {
  constexpr std::size_t kPad = 16;
  float buffer[3 * (kBlock + kPad)];
  Code codes[kBlock + kPad];
  std::uint32_t again[kBlock + kPad];
  std::size_t start = 0, kept = 0;
  while (start < k) {
    const std::size_t n = std::min(kBlock, k - start);
    for (std::size_t s = 0; s < n; ++s) std::memcpy(buffer + 3 * s, xyz + 3 * std::size_t{deferred[start + s]}, 12);
    const std::size_t padded = (n + kPad - 1) / kPad * kPad;
    for (std::size_t s = n; s < padded; ++s) std::memcpy(buffer + 3 * s, buffer + 3 * (n - 1), 12);
    const std::size_t m = exact(buffer, padded, codes, again);
    // The padding's lanes come last in `again` and are never matched.
    std::size_t a = 0;
    for (std::size_t s = 0; s < n; ++s) {
      const std::uint32_t index = deferred[start + s];
      if (a < m && again[a] == s) deferred[kept++] = index, ++a;
      else out[index] = codes[s];
    }
    start += n;
  }
  return kept;
}

// Runs kernel(xyz, n, out, deferred) over blocks of a strided float3 input,
// then the scalar reference (unit_direction + encode_unit) on what it defers.
template <class Kernel, class Scalar>
void encode_blocks(const std::byte* in, std::size_t stride, std::size_t count, std::uint32_t* out,
                   EncodeReport& report, Kernel kernel, Scalar encode_unit) {
  float buffer[3 * kBlock];
  std::uint32_t deferred[kBlock];
  for (std::size_t start = 0; start < count; start += kBlock) {
    const std::size_t n = std::min(kBlock, count - start);
    const std::byte* p = in + start * stride;
    const float* xyz = reinterpret_cast<const float*>(p);
    if (stride != sizeof(Float3) || reinterpret_cast<std::uintptr_t>(p) % alignof(float) != 0) {
      for (std::size_t i = 0; i < n; ++i) std::memcpy(buffer + 3 * i, p + i * stride, sizeof(Float3));
      xyz = buffer;
    }
    const std::size_t k = kernel(xyz, n, out + start, deferred);
    for (std::size_t s = 0; s < k; ++s) {
      const std::size_t i = deferred[s];
      const Float3 f{xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
      const std::optional<Vec3> u = unit_direction(to_vec3(f));
      if (!u) {
        if (report.invalid_count++ == 0) report.first_invalid = start + i;
        out[start + i] = 0;
      } else {
        out[start + i] = encode_unit(*u);
      }
    }
  }
}

// Runs kernel(codes, n, xyz, deferred, stream) over blocks, writing a
// strided float3 output, then the codec's own reference (is_valid,
// decode_valid) on what it defers. When streaming into contiguous float3, a
// first short block brings the output to a 64-byte boundary, so that every
// later block starts on one (a block is 12 KiB) and no cache line is written
// both by the kernel's non-temporal stores and by cached ones, except at the
// batch's two ends.
template <class Kernel>
void decode_blocks(const CodecCore& codec, const std::uint32_t* in, std::size_t count, std::byte* out, std::size_t stride,
                   DecodeReport& report, bool streaming, Kernel kernel) {
  static_assert(kBlock * sizeof(Float3) % 64 == 0);
  float buffer[3 * kBlock];
  std::uint32_t deferred[kBlock];
  const auto address = reinterpret_cast<std::uintptr_t>(out);
  const bool direct = stride == sizeof(Float3) && address % alignof(float) == 0;
  std::size_t lead = 0;
  if (streaming && direct)
    while ((address + lead * sizeof(Float3)) % 64 != 0) ++lead;
  for (std::size_t start = 0, n = 0; start < count; start += n) {
    n = std::min(start == 0 && lead != 0 ? lead : kBlock, count - start);
    std::byte* p = out + start * stride;
    float* xyz = direct ? reinterpret_cast<float*>(p) : buffer;
    const std::size_t k = kernel(in + start, n, xyz, deferred, streaming && direct);
    for (std::size_t s = 0; s < k; ++s) {
      const std::size_t i = deferred[s];
      Float3 f{};
      if (codec.is_valid(in[start + i])) f = codec.decode_valid(in[start + i]);
      else if (report.invalid_count++ == 0) report.first_invalid = start + i;
      xyz[3 * i] = f.x, xyz[3 * i + 1] = f.y, xyz[3 * i + 2] = f.z;
    }
    if (!direct)
      for (std::size_t i = 0; i < n; ++i) std::memcpy(p + i * stride, buffer + 3 * i, sizeof(Float3));
  }
}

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

// decode_strided of a codec whose decode is one table lookup.
// nan_invalid: as lookup_decode's.
inline void lookup_decode_blocks(const CodecCore& codec, const HugePageVector<float>& table, const std::uint32_t* in,
                                 std::size_t count, std::byte* out, std::size_t stride, DecodeReport& report,
                                 bool streaming, bool nan_invalid = false) {
  const auto size = static_cast<std::uint32_t>(table.size() / 3);
  decode_blocks(codec, in, count, out, stride, report, streaming,
                [&](const std::uint32_t* codes, std::size_t n, float* xyz, std::uint32_t* deferred, bool stream) {
                  return lookup_decode(table.data(), size, codes, n, xyz, deferred, stream, nan_invalid);
                });
}

}  // namespace normpack::simd
