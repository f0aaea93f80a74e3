// The lattice decode (lattice_decode.hpp for the contract and DenseTables,
// barycentric_tables.hpp for the barycentric tables), compiled once per
// target (foreach_target.h) and dispatched to the best the CPU runs.
//
// Scalar reference: float_lattice_point (lattice_decode.hpp), of the weights
// and corners each codec's decode_valid reads from the code:
// BarycentricCodec::decode_valid (codecs/paper/barycentric_codec.cpp: the
// face and two weights from the code's fields) and
// DenseBarycentricCodec::decode_valid (codecs/own/dense_barycentric_codec.cpp:
// a record and three weights from the dense numbering, the rank by
// dense_interior_unrank).
//
// Kernels: the float operations of float_lattice_point in its order, lane by
// lane (LatticePoint and DecodeLatticePoints, which both share), after
// BarycentricDecodeLoop's or DenseDecodeLoop's integer arithmetic for the
// weights and corners; every lane decoded so is the reference's bit for bit.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/lattice_decode.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <algorithm>
#include <array>
#include <hwy/cache_control.h>
#include <hwy/highway.h>

#include "kernels/lattice_decode.hpp"
// Per target, like this file: what the kernel families share.
#include "kernels/simd_primitives-inl.h"

HWY_BEFORE_NAMESPACE();
namespace normpack::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// ---- the float lattice point, normalised and stored, shared -------------------

// Stores x, y, z lanes interleaved (x0 y0 z0 x1 ...). On AVX-512 by two
// permutes per output vector (output float p is component p % 3 of lane
// p / 3), and, when `stream`, with non-temporal stores (xyz 64-byte aligned).
HWY_INLINE void StoreXyz(VF x, VF y, VF z, float* xyz, bool stream) {
#if HWY_TARGET <= HWY_AVX3
  alignas(64) static constexpr auto kIndex = [] {
    std::array<std::array<std::int32_t, 16>, 3> idx{};
    for (int o = 0; o < 3; ++o)
      for (int l = 0; l < 16; ++l) {
        const int p = 16 * o + l;
        idx[o][l] = p / 3 + (p % 3 == 1 ? 16 : 0);  // x or y (two-source), or z's lane
      }
    return idx;
  }();
  for (int o = 0; o < 3; ++o) {
    const __m512i idx = _mm512_load_si512(kIndex[o].data());
    const __mmask16 from_z = static_cast<__mmask16>(o == 0 ? 0x4924 : o == 1 ? 0x2492 : 0x9249);
    const __m512 v = _mm512_mask_permutexvar_ps(_mm512_permutex2var_ps(x.raw, idx, y.raw), from_z, idx, z.raw);
    if (stream) _mm512_stream_ps(xyz + 16 * o, v);
    else _mm512_storeu_ps(xyz + 16 * o, v);
  }
#else
  (void)stream;
  hn::StoreInterleaved3(x, y, z, DF32(), xyz);
#endif
}

// The float lattice point of each lane (CornerSum) and its p.p (1 where
// not `ok`): the first half of the float decode both barycentric decoders
// share (float_lattice_point in lattice_decode.hpp is its scalar reference);
// DecodeLatticePoints does the rest.
HWY_INLINE void LatticePoint(VF w0, VF w1, VF w2, const VF corner[9], MF ok, VF p[3], VF& len2) {
  CornerSum(w0, w1, w2, corner, p);
  len2 = hn::IfThenElse(ok, hn::Add(hn::Add(hn::Mul(p[0], p[0]), hn::Mul(p[1], p[1])), hn::Mul(p[2], p[2])),
                        hn::Set(DF32(), 1.0f));
}

// Decodes `count` codes: point(i, p, len2) gives the lattice points of codes
// i .. i + N - 1 (LatticePoint) and which are valid; each is normalised as
// p * (1 / sqrt(p.p)), stored interleaved; invalid lanes (normalised by 1)
// and the last count % N codes are deferred, in index order.
// kTwoPasses: in blocks, two passes each, the points into a buffer, then
// their normalisation. In one pass, the square root and division (about 25
// cycles of latency) hold the reorder window up behind the next vector's
// loads and transposes; apart, the first pass has no long chain and the
// second is short enough for many to overlap. That pays for the barycentric
// decode on AVX2 and SSE4; the dense decoder, whose points take twice the
// work, was slower in two passes and stays in one, and so does AVX-512,
// where two passes were slower too (docs/performance.md).
// `stream` (and xyz 64-byte aligned): non-temporal stores, on AVX-512, of
// 256 normals at a time staged in L1 (3 KB), in a burst, which was faster
// than streaming each vector as it is made (which waits on its square root
// and division) and than interleaving the previous stage's stores with the
// next one's arithmetic (on AVX2, staging gained nothing beyond the noise).
template <bool kTwoPasses, class PointFn>
HWY_INLINE std::size_t DecodeLatticePoints(std::size_t count, float* xyz, std::uint32_t* deferred, bool stream,
                                           const PointFn& point) {
  const DF32 df;
  const std::size_t N = hn::Lanes(df);
  constexpr std::size_t kPass = 128;  // a multiple of every target's lanes; the buffer, 2 KB, stays in L1
  stream = stream && HWY_TARGET <= HWY_AVX3 && reinterpret_cast<std::uintptr_t>(xyz) % 64 == 0;
  HWY_ALIGN float buffer[4][kPass];
  const VF one = hn::Set(df, 1.0f);
  const auto store = [&](VF x, VF y, VF z, VF len2, float* out, bool nt = false) {
    const VF inv = hn::Div(one, hn::Sqrt(len2));
    StoreXyz(hn::Mul(x, inv), hn::Mul(y, inv), hn::Mul(z, inv), out, nt);
  };
  std::size_t k = 0, i = 0;
  for (; kTwoPasses && i + kPass <= count; i += kPass) {
    for (std::size_t b = 0; b < kPass; b += N) {
      VF p[3], len2;
      const MF ok = point(i + b, p, len2);
      for (int a = 0; a < 3; ++a) hn::Store(p[a], df, buffer[a] + b);
      hn::Store(len2, df, buffer[3] + b);
      if (HWY_UNLIKELY(!hn::AllTrue(df, ok))) k = Defer(df, hn::Not(ok), i + b, deferred, k);
    }
    for (std::size_t b = 0; b < kPass; b += N)
      store(hn::Load(df, buffer[0] + b), hn::Load(df, buffer[1] + b), hn::Load(df, buffer[2] + b),
            hn::Load(df, buffer[3] + b), xyz + 3 * (i + b), stream);
  }
#if HWY_TARGET <= HWY_AVX3
  if (stream) {
    constexpr std::size_t kStage = 256;
    HWY_ALIGN float stage[3 * kStage];
    for (; i + kStage <= count; i += kStage) {
      for (std::size_t b = 0; b < kStage; b += N) {
        VF p[3], len2;
        const MF ok = point(i + b, p, len2);
        store(p[0], p[1], p[2], len2, stage + 3 * b);
        if (HWY_UNLIKELY(!hn::AllTrue(df, ok))) k = Defer(df, hn::Not(ok), i + b, deferred, k);
      }
      for (std::size_t q = 0; q < 3 * kStage; q += 16) _mm512_stream_ps(xyz + 3 * i + q, _mm512_load_ps(stage + q));
    }
  }
#endif
  for (; i + N <= count; i += N) {
    VF p[3], len2;
    const MF ok = point(i, p, len2);
    store(p[0], p[1], p[2], len2, xyz + 3 * i, stream);
    if (HWY_UNLIKELY(!hn::AllTrue(df, ok))) k = Defer(df, hn::Not(ok), i, deferred, k);
  }
  if (stream) hwy::FlushStream();
  for (; i < count; ++i) deferred[k++] = static_cast<std::uint32_t>(i);
  return k;
}

// ---- the barycentric decode ----------------------------------------------------

// Barycentric decode, 16 lanes on AVX-512: BarycentricCodec::decode_valid
// (the same float operations in the same order) for valid codes; invalid
// ones are deferred. kPermute: faces by FaceValue's permutes (AVX-512, at
// most 64 faces), else by FaceValues (row loads or gathers); a template
// parameter, and the columns in locals, so that the loop has no branch and
// reloads nothing.
template <bool kPermute>
HWY_INLINE std::size_t BarycentricDecodeLoop(const BarycentricTables& t, const std::uint32_t* codes,
                                             std::size_t count, float* xyz, std::uint32_t* deferred, bool stream) {
  const DF32 df;
  const DI32F di;
  const int c = static_cast<int>(t.coord_bits);
  // Every quantity below fits a signed lane: the face field has at most
  // 32 - 2c <= 30 bits, i + j < 2^31.
  const VI mask = hn::Set(di, static_cast<std::int32_t>((1u << c) - 1)),
           faces = hn::Set(di, static_cast<std::int32_t>(std::min<std::uint32_t>(t.faces, INT32_MAX))),
           dd = hn::Set(di, static_cast<std::int32_t>(t.d)), past = hn::Set(di, static_cast<std::int32_t>(t.d + 1));
  const float* column[9];
  for (int q = 0; q < 9; ++q) column[q] = t.float_corners + std::size_t{t.column_stride} * q;
  constexpr bool kTwoPasses = HWY_TARGET > HWY_AVX3;
  return DecodeLatticePoints<kTwoPasses>(count, xyz, deferred, stream, [&](std::size_t i, VF p[3], VF& len2) {
    const VI code = hn::BitCast(di, hn::LoadU(hn::RebindToUnsigned<DF32>(), codes + i));
    const VI face = hn::BitCast(di, hn::ShiftRightSame(hn::BitCast(hn::RebindToUnsigned<DF32>(), code), 2 * c));
    const VI ci = hn::And(hn::ShiftRightSame(code, c), mask), cj = hn::And(code, mask);
    const auto valid = hn::And(hn::Lt(face, faces), hn::Lt(hn::Add(ci, cj), past));
    const VI safe = hn::IfThenElseZero(valid, face);
    const VF wi = hn::ConvertTo(df, ci), wj = hn::ConvertTo(df, cj),
             wk = hn::ConvertTo(df, hn::IfThenElseZero(valid, hn::Sub(hn::Sub(dd, ci), cj)));
    VF corner[9];
    FaceValues<kPermute>(column, t.face_rows + kFaceCornerRows, safe, corner);
    const MF ok = hn::RebindMask(df, valid);
    LatticePoint(wi, wj, wk, corner, ok, p, len2);
    return ok;
  });
}

std::size_t BarycentricDecode(const BarycentricTables& t, const std::uint32_t* codes, std::size_t count, float* xyz,
                              std::uint32_t* deferred, bool stream) {
  if (HWY_TARGET <= HWY_AVX3 && t.faces <= 64)
    return BarycentricDecodeLoop<true>(t, codes, count, xyz, deferred, stream);
  return BarycentricDecodeLoop<false>(t, codes, count, xyz, deferred, stream);
}

// ---- the dense-barycentric decode ---------------------------------------------------

// floor(r / m) and r mod m for unsigned r below 2^32, 1 <= m < 2^30 and
// r / m < 2^21, given rf, r as a float: exact when r < 2^24, else
// correctly rounded (Highway's unsigned ConvertTo: on every target one
// rounding of the exact high half times 2^16 plus the low half, or the
// hardware's). The float quotient rf fl(1/fl(m)),
// rounded at most four times (r, m above 2^24, 1/m, the product), is
// within 4.001 2^-24 (r / m) < 1/2 of r / m (twice and 1/4 for the narrow
// kernel, r and m exact), so its floor is off by at most one, which one
// correction each way removes; r - q m wraps in 32-bit lanes, but its exact
// value, between -m and 2 m, fits a signed one.
HWY_INLINE VI DivideSmall(VI r, VF rf, VI m, VF inv_m, VI& rem) {
  const DI32F di;
  VI q = hn::ConvertTo(di, hn::Floor(hn::Mul(rf, inv_m)));
  rem = hn::Sub(r, hn::Mul(q, m));
  const VI one = hn::Set(di, 1), zero = hn::Zero(di);
  const auto low = hn::Lt(rem, zero), high = hn::Not(hn::Lt(rem, m));
  q = hn::Add(q, hn::IfThenElseZero(high, one));
  q = hn::Sub(q, hn::IfThenElseZero(low, one));
  rem = hn::Add(rem, hn::IfThenElseZero(low, m));
  rem = hn::Sub(rem, hn::IfThenElseZero(high, m));
  return q;
}

// dense_interior_unrank of each lane's rank (DenseTables::kernel): n =
// floor((sqrt(8 rank + 1) - 1) / 2) in float; then k - 1 = rank - n (n + 1)
// / 2 and j = n - (k - 1) + 1.
// Narrow (ranks below 2^21): the float floor is n exactly, with no
// correction. x = 8 rank + 1 < 2^24 is exact; with m = 2n + 1, m^2 <= x, so
// s = fl(sqrt(x)) >= m (rounding is monotonic and m is a float), and x <=
// (m + 2)^2 - 8 (x and odd squares are 1 mod 8), so sqrt(x) <= M - 4 / M
// for M = m + 2 <= 4097, a gap of more than 2^-11 below the float M, and s's
// rounding error is at most 2^-13 (s < 4096): s < M. s - 1 and the halving
// are exact, so (s - 1) / 2 lies in [n, n + 1). (The DenseDecode test
// decodes every rank of octahedron's first face at 24 bits, 2,092,035 of the
// 2^21, and fails with 2^-9 added to or taken from s.) Without the two
// corrections, two 32-bit multiplications among them, the narrow decode is
// faster.
// kWide (ranks below 2^29, for codes of up to 32 bits): 8 fl(rank) + 1 is
// rounded twice, the square root once, the subtraction once, so the
// estimate is within 1.5 2^-24 sqrt(2^32 + 1) < 0.01, its floor off by at
// most one, which one exact correction each way removes; n < 2^15 (n (n +
// 1) / 2 <= rank < 2^29) keeps the largest product, (n + 1)(n + 2), in a
// signed lane. A gather from a table of the pairs (256 KB at covering-130,
// 24 bits) instead left the decode waiting on L2 a quarter of its time;
// this arithmetic, with DivideSmall's single correction and single
// division, is much faster (and two passes, as BarycentricDecodeLoop's on
// AVX2, gained nothing here).
template <bool kWide>
HWY_INLINE void UnrankInterior(VI rank, VI& j, VI& k) {
  const DF32 df;
  const DI32F di;
  const VI one = hn::Set(di, 1);
  const VF arg = kWide ? hn::Add(hn::Mul(hn::ConvertTo(df, rank), hn::Set(df, 8.0f)), hn::Set(df, 1.0f))
                       : hn::ConvertTo(df, hn::Add(hn::ShiftLeft<3>(rank), one));
  const VF s = hn::Sqrt(arg);
  VI n = hn::Max(hn::ConvertTo(di, hn::Floor(hn::Mul(hn::Sub(s, hn::Set(df, 1.0f)), hn::Set(df, 0.5f)))), hn::Zero(di));
  const auto triangle = [&](VI m) { return hn::ShiftRight<1>(hn::Mul(m, hn::Add(m, one))); };
  if constexpr (kWide) {
    n = hn::Sub(n, hn::IfThenElseZero(hn::Gt(triangle(n), rank), one));
    n = hn::Add(n, hn::IfThenElseZero(hn::Not(hn::Gt(triangle(hn::Add(n, one)), rank)), one));
  }
  const VI k1 = hn::Sub(rank, triangle(n));
  j = hn::Add(hn::Sub(n, k1), one);
  k = hn::Add(k1, one);
}

// DenseBarycentricCodec::decode_valid lane by lane (records and weights as
// DenseTables says, then the barycentric float decode); invalid codes are
// deferred. kWide: 32-bit codes and ranks up to 2^29 (DenseTables::wide),
// at the cost of unsigned compares (Highway flips each side's sign bit
// below AVX-512), so that codes of 2^31 and above are invalid or face codes
// as they are, and of a rounded conversion of r and of the rank; the narrow
// kernel keeps signed compares and exact conversions.
template <bool kWide>
HWY_NOINLINE std::size_t DenseDecodeLoop(const DenseTables& t, const std::uint32_t* codes, std::size_t count, float* xyz,
                                         std::uint32_t* deferred, bool stream) {
  const DF32 df;
  const DI32F di;
  const hn::RebindToUnsigned<DI32F> du;
  const auto set = [&](std::uint32_t v) { return hn::Set(di, static_cast<std::int32_t>(v)); };
  const VI total = set(t.codes), v0 = set(t.vertices), ffc = set(t.first_face_code), dd = set(t.d),
           interior = set(t.interior), edge_len = set(t.d - 1), faces = set(t.faces),
           vertex_records = set(t.faces + t.edges);
  const VF inv_interior = hn::Set(df, 1.0f / static_cast<float>(t.interior)),
           inv_edge = hn::Set(df, 1.0f / static_cast<float>(std::max<std::uint32_t>(t.d - 1, 1)));
  const float* column[9];
  for (int q = 0; q < 9; ++q) column[q] = t.records + std::size_t{t.record_stride} * q;
  // Inlined by force: in a template the lambda has vague linkage, and gcc
  // 12 then kept it out of line (a call a vector, markedly slower).
  const auto point = [&](std::size_t i, VF p[3], VF& len2) __attribute__((always_inline)) {
    const VI raw = hn::BitCast(di, hn::LoadU(hn::RebindToUnsigned<DF32>(), codes + i));
    hn::Mask<DI32F> valid, is_vertex, is_face;
    VI code;
    // Invalid lanes are decoded as code 0 (a base vertex), and deferred.
    if constexpr (kWide) {
      const auto below = [&](VI a, VI b) { return hn::RebindMask(di, hn::Lt(hn::BitCast(du, a), hn::BitCast(du, b))); };
      valid = below(raw, total);
      code = hn::IfThenElseZero(valid, raw);
      is_vertex = below(code, v0), is_face = hn::Not(below(code, ffc));
    } else {  // codes below 2^24 < 2^31: signed compares
      valid = hn::And(hn::Not(hn::Lt(raw, hn::Zero(di))), hn::Lt(raw, total));
      code = hn::IfThenElseZero(valid, raw);
      is_vertex = hn::Lt(code, v0), is_face = hn::Not(hn::Lt(code, ffc));
    }
    // r as a float (DivideSmall): the wide kernel's r may pass 2^31.
    const auto to_float = [&](VI r) { return kWide ? hn::ConvertTo(df, hn::BitCast(du, r)) : hn::ConvertTo(df, r); };
    VI record;
    VF fa, fb, fc;
    if (hn::AllTrue(di, is_face)) {
      // Every lane a face's interior point (about seven vectors in eight at
      // 24 bits, where edges and vertices hold 0.8% of the codes): the
      // general path's selects all pick the face operands then, and cost
      // the loop about a twentieth.
      const VI r = hn::Sub(code, ffc);
      VI rem, j, kk;
      record = DivideSmall(r, to_float(r), interior, inv_interior, rem);
      UnrankInterior<kWide>(rem, j, kk);
      fa = hn::ConvertTo(df, hn::Sub(hn::Sub(dd, j), kk)), fb = hn::ConvertTo(df, j), fc = hn::ConvertTo(df, kk);
    } else {
      const auto is_edge = hn::AndNot(is_vertex, hn::Not(is_face));
      // One division for both: a face code's face and rank (by the interior
      // count), an edge code's edge and t - 1 (by d - 1).
      const VI r = hn::IfThenElse(is_face, hn::Sub(code, ffc), hn::IfThenElseZero(is_edge, hn::Sub(code, v0)));
      VI rem;
      const VI q = DivideSmall(r, to_float(r), hn::IfThenElse(is_face, interior, edge_len),
                               hn::IfThenElse(hn::RebindMask(df, is_face), inv_interior, inv_edge), rem);
      record = hn::IfThenElse(is_face, q, hn::IfThenElse(is_vertex, hn::Add(vertex_records, code), hn::Add(faces, q)));
      VI j, kk;
      UnrankInterior<kWide>(hn::IfThenElseZero(is_face, rem), j, kk);
      const VI te = hn::Add(rem, hn::Set(di, 1));
      const VI wa = hn::IfThenElse(is_face, hn::Sub(hn::Sub(dd, j), kk), hn::IfThenElse(is_vertex, dd, hn::Sub(dd, te)));
      const VI wb = hn::IfThenElse(is_face, j, hn::IfThenElseZero(is_edge, te));
      const VI wc = hn::IfThenElseZero(is_face, kk);
      fa = hn::ConvertTo(df, wa), fb = hn::ConvertTo(df, wb), fc = hn::ConvertTo(df, wc);
    }
    VF corner[9];
#ifdef NORMPACK_ROW_LOADS
    LoadRows<kCornerRowShift>(t.corners4, record, corner);
    (void)column;
#else
    for (int q = 0; q < 9; ++q) corner[q] = hn::GatherIndex(df, column[q], record);
#endif
    const MF ok = hn::RebindMask(df, valid);
    LatticePoint(fa, fb, fc, corner, ok, p, len2);
    return ok;
  };
  return DecodeLatticePoints<false>(count, xyz, deferred, stream, point);
}

std::size_t DenseDecode(const DenseTables& t, const std::uint32_t* codes, std::size_t count, float* xyz,
                        std::uint32_t* deferred, bool stream) {
  return t.wide ? DenseDecodeLoop<true>(t, codes, count, xyz, deferred, stream)
                : DenseDecodeLoop<false>(t, codes, count, xyz, deferred, stream);
}

}  // namespace HWY_NAMESPACE
}  // namespace normpack::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace normpack::simd {

HWY_EXPORT(BarycentricDecode);
HWY_EXPORT(DenseDecode);

std::size_t barycentric_decode(const BarycentricTables& t, const std::uint32_t* codes, std::size_t count, float* xyz,
                               std::uint32_t* deferred, bool stream) {
  return HWY_DYNAMIC_DISPATCH(BarycentricDecode)(t, codes, count, xyz, deferred, stream);
}

std::size_t dense_decode(const DenseTables& t, const std::uint32_t* codes, std::size_t count, float* xyz,
                         std::uint32_t* deferred, bool stream) {
  if (!t.kernel) {
    for (std::size_t i = 0; i < count; ++i) deferred[i] = static_cast<std::uint32_t>(i);
    return count;
  }
  return HWY_DYNAMIC_DISPATCH(DenseDecode)(t, codes, count, xyz, deferred, stream);
}

}  // namespace normpack::simd
#endif  // HWY_ONCE
