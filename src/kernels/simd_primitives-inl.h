// What more than one kernel family needs, for every Highway target: each
// kernel file (lookup_decode.cpp, nearest_vertex_encode.cpp,
// barycentric_encode.cpp, lattice_decode.cpp, octahedral_encode_decode.cpp)
// includes it after hwy/highway.h, as Highway's -inl.h headers are (the
// guard below toggles once per target). A helper that one family alone uses
// stays in that family's file.
// - Defer, for masks of any lane type; LoadDefers.
// - Exact repeats in double: unit_direction (LoadUnit).
// - Float filters: NormalizeF, Chord2F, ClearlyNearer, ClearlyNearerRatio,
//   and the float cube-map cell, LoadCellF.
// - Row loads (x86): TransposeBlocks, LoadRows.
// - The barycentric tables' per-face floats (FaceValue, FaceValues) and the
//   float lattice point (CornerSum), which the encoder and decoder share.
//
// The float kernels decide in single precision, 16 lanes on AVX-512, and
// keep a decision only when its rounding cannot have changed it: every
// quantity compared carries a proven error bound, and a lane whose decision
// lies within that bound of a boundary is deferred to the double reference.
// So the codes are the reference's, on every target, and the float path
// only decides which lanes need the reference.
#if defined(NORMPACK_KERNELS_SIMD_PRIMITIVES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef NORMPACK_KERNELS_SIMD_PRIMITIVES_INL_H_
#undef NORMPACK_KERNELS_SIMD_PRIMITIVES_INL_H_
#else
#define NORMPACK_KERNELS_SIMD_PRIMITIVES_INL_H_
#endif

#include <cstddef>
#include <cstdint>
#include <hwy/highway.h>

#include "kernels/barycentric_tables.hpp"

HWY_BEFORE_NAMESPACE();
namespace normpack::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Appends the indices (base + lane) of the true lanes of m, a mask of any
// lane type.
template <class DT>
HWY_INLINE std::size_t Defer(DT d, hn::Mask<DT> m, std::size_t base, std::uint32_t* deferred, std::size_t k) {
  if (hn::AllFalse(d, m)) return k;
  uint8_t bits[(HWY_MAX_BYTES / sizeof(hn::TFromD<DT>) + 7) / 8 + 8] = {};
  hn::StoreMaskBits(d, m, bits);
  for (std::size_t l = 0; l < hn::Lanes(d); ++l)
    if (bits[l / 8] >> (l % 8) & 1) deferred[k++] = static_cast<std::uint32_t>(base + l);
  return k;
}

// ---- exact repeats in double ------------------------------------------------------

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;
using M = hn::Mask<D>;
using DF = hn::Rebind<float, D>;

// unit_direction (codec.cpp) of float triples: lanes with no direction are
// flagged in `bad` and get (1, 0, 0).
HWY_INLINE void LoadUnit(const float* xyz, V& x, V& y, V& z, M& bad) {
  const D d;
  const DF df;
  hn::Vec<DF> fx, fy, fz;
  hn::LoadInterleaved3(df, xyz, fx, fy, fz);
  x = hn::PromoteTo(d, fx), y = hn::PromoteTo(d, fy), z = hn::PromoteTo(d, fz);
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
  const M finite = hn::And(hn::And(hn::IsFinite(x), hn::IsFinite(y)), hn::IsFinite(z));
  x = hn::IfThenElseZero(finite, x), y = hn::IfThenElseZero(finite, y), z = hn::IfThenElseZero(finite, z);
  V m = hn::Max(hn::Max(hn::Abs(x), hn::Abs(y)), hn::Abs(z));
  bad = hn::Or(hn::Not(finite), hn::Eq(m, zero));
  x = hn::IfThenElse(bad, one, x);
  m = hn::IfThenElse(bad, one, m);
  const V inv = hn::Div(one, m);
  const V sx = hn::Mul(inv, x), sy = hn::Mul(inv, y), sz = hn::Mul(inv, z);
  const V len = hn::Sqrt(hn::Add(hn::Add(hn::Mul(sx, sx), hn::Mul(sy, sy)), hn::Mul(sz, sz)));
  const V k = hn::Div(one, len);
  x = hn::Mul(k, sx), y = hn::Mul(k, sy), z = hn::Mul(k, sz);
}

// ---- float filters ---------------------------------------------------------------

using DF32 = hn::ScalableTag<float>;
using VF = hn::Vec<DF32>;
using MF = hn::Mask<DF32>;
using DI32F = hn::RebindToSigned<DF32>;
using VI = hn::Vec<DI32F>;

constexpr float kUnitRoundoff = 0x1p-24f;  // u: |fl(x) - x| <= u |x|

// Unit vectors in float: each component within 8u of the exact unit vector's
// (squares and sums 3u, sqrt and division 2.5u, the product u, with room).
HWY_INLINE void NormalizeF(VF& x, VF& y, VF& z) {
  const DF32 df;
  const VF s = hn::Add(hn::Add(hn::Mul(x, x), hn::Mul(y, y)), hn::Mul(z, z));
  const VF k = hn::Div(hn::Set(df, 1.0f), hn::Sqrt(s));
  x = hn::Mul(x, k), y = hn::Mul(y, k), z = hn::Mul(z, k);
}

HWY_INLINE VF Chord2F(VF nx, VF ny, VF nz, VF vx, VF vy, VF vz) {
  const VF dx = hn::Sub(nx, vx), dy = hn::Sub(ny, vy), dz = hn::Sub(nz, vz);
  return hn::Add(hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy)), hn::Mul(dz, dz));
}

// Whether the nearest of two squared chords computed in float (b <= s) is
// the nearest exactly and in the reference's double arithmetic, given that
// each computed difference vector n - v is off by at most delta (as a
// vector): a computed c2 is then off by at most 2 sqrt(c2) delta + 3
// delta^2 + 4u c2, and the double reference by under 3e-15 per chord,
// which the delta terms cover many times over. The default, 16u, is the
// paper kernels' (the unit vector 8u per component, the float vertex u,
// the subtraction u |n - v|; as vectors, with room); each caller with
// another derives its own. `slack`: how much the exact squared chords must
// differ by beyond that (a caller whose reference decides otherwise than
// by comparing these two chords needs more: NearestVertexGrid's labelled
// batches).
//
// So a lane is kept when s - b > m1 + m2, m1 = 2 delta (sqrt(b) + sqrt(s)),
// m2 = 4u (b + s) + 6 delta^2 + slack, tested without square roots (two a
// vector cost more than the rest of the test): g = s - b - m2 > 0
// and g^2 > 8 delta^2 (b + s) (1 + 2^-8), since (sqrt(b) + sqrt(s))^2 <=
// 2 (b + s), with equality at the ties that matter. The float roundings of
// g (at most u (s - b) + 3u m2 + u g) and of the two squares are covered by
// the 2^-8: a kept g exceeds m1 (1 + 2^-10), and 4u m2 + 2u m1 < 2^-10 m1
// because s - b > m2 makes b + s at least 6 delta^2 + slack (delta >= 16u and
// slack <= 2^-20, as every caller's). A b or s of 1e30 (no such candidate)
// squares to infinity, which still compares as it should.
HWY_INLINE MF ClearlyNearer(VF b, VF s, float delta = 16 * kUnitRoundoff, float slack = 1e-14f) {
  const DF32 df;
  const VF bs = hn::Add(b, s);
  const VF m2 = hn::MulAdd(hn::Set(df, 4 * kUnitRoundoff), bs, hn::Set(df, 6 * delta * delta + slack));
  const VF g = hn::Sub(hn::Sub(s, b), m2);
  const VF m1_squared = hn::Mul(hn::Set(df, 8 * delta * delta * (1 + 0x1p-8f)), bs);
  return hn::And(hn::Gt(g, hn::Zero(df)), hn::Gt(hn::Mul(g, g), m1_squared));
}

// ClearlyNearer for values given as ratios b = X / P and s = Y / P (P >
// 0, X = S_b L_s, Y = S_s L_b, P = L_b L_s for ratios S / L), each off by at
// most 2 sqrt(c) delta + 3 delta^2 + rel c, without dividing: the same test
// multiplied through by P, with one more delta^2 and 4u more of rel: 2u for
// the roundings of the three products, 2u for those of the comparisons
// that chose the second (the third point's ratio may be below the second's
// by that much, and is then still beyond the margin, as in ClearlyNearer,
// where the third is farther than the second). An infinite ratio (S = 1,
// L = 0) never passes as b and always as s, since then X = P = 0 < Y.
HWY_INLINE MF ClearlyNearerRatio(VF x, VF y, VF p, float delta, float rel, float slack = 1e-14f) {
  const DF32 df;
  const VF xy = hn::Add(x, y);
  const VF m2 = hn::MulAdd(hn::Set(df, rel + 4 * kUnitRoundoff), xy, hn::Mul(hn::Set(df, 7 * delta * delta + slack), p));
  const VF g = hn::Sub(hn::Sub(y, x), m2);
  const VF m1_squared = hn::Mul(hn::Mul(hn::Set(df, 8 * delta * delta * (1 + 0x1p-8f)), xy), p);
  return hn::And(hn::Gt(g, hn::Zero(df)), hn::Gt(hn::Mul(g, g), m1_squared));
}

// ---- the float cube-map cell ----------------------------------------------------

// Raw float triples, their float unit vectors and the cube-map cell, or
// `defer` where the float cell might differ from CubeGrid::cell of the
// reference's double unit vector. Lanes deferred here get the direction
// (1, 0, 0) so that their lookups stay in range.
//
// The cell: comparing raw |components| is exact, and the reference's scaled
// components keep every order that is strict by more than a relative 2^-20,
// so the major axis agrees unless the two largest are that close. The cell
// coordinate t = (p / |major| + 1) R / 2 in [0, R] is off by at most
// (3 R / 2 + R) u in float (and 1e-15 R in the reference), so floor(t)
// agrees unless t is within 8 R u of an integer.
HWY_INLINE VI LoadCellF(const float* xyz, float resolution, VF& x, VF& y, VF& z, MF& defer) {
  const DF32 df;
  const DI32F di;
  hn::LoadInterleaved3(df, xyz, x, y, z);
  const VF one = hn::Set(df, 1.0f), zero = hn::Zero(df);
  const MF finite = hn::And(hn::And(hn::IsFinite(x), hn::IsFinite(y)), hn::IsFinite(z));
  x = hn::IfThenElseZero(finite, x), y = hn::IfThenElseZero(finite, y), z = hn::IfThenElseZero(finite, z);
  VF ax = hn::Abs(x), ay = hn::Abs(y), az = hn::Abs(z);
  const VF m = hn::Max(hn::Max(ax, ay), az);
  const VF second = hn::Max(hn::Min(ax, ay), hn::Min(hn::Max(ax, ay), az));
  // Magnitudes in [2^-40, 2^40]: the squares below neither overflow nor
  // lose the largest component to underflow.
  defer = hn::Not(hn::And(finite, hn::And(hn::Ge(m, hn::Set(df, 0x1p-40f)), hn::Le(m, hn::Set(df, 0x1p40f)))));
  defer = hn::Or(defer, hn::Ge(second, hn::Mul(m, hn::Set(df, 1.0f - 0x1p-20f))));
  x = hn::IfThenElse(defer, one, x), y = hn::IfThenElseZero(hn::Not(defer), y),
  z = hn::IfThenElseZero(hn::Not(defer), z);
  ax = hn::Abs(x), ay = hn::Abs(y), az = hn::Abs(z);

  const MF mx = hn::And(hn::Ge(ax, ay), hn::Ge(ax, az));
  const MF my = hn::AndNot(mx, hn::Ge(ay, az));
  const VF major = hn::IfThenElse(mx, x, hn::IfThenElse(my, y, z));
  const VF p = hn::IfThenElse(mx, y, hn::IfThenElse(my, z, x));
  const VF q = hn::IfThenElse(mx, z, hn::IfThenElse(my, x, y));
  const VI axis = hn::IfThenElse(hn::RebindMask(di, mx), hn::Zero(di),
                                 hn::IfThenElse(hn::RebindMask(di, my), hn::Set(di, 1), hn::Set(di, 2)));
  const VI face = hn::Add(hn::ShiftLeft<1>(axis), hn::IfThenElseZero(hn::RebindMask(di, hn::Lt(major, zero)),
                                                                     hn::Set(di, 1)));
  const VF inv = hn::Div(one, hn::Abs(major));
  const VF half = hn::Set(df, 0.5f * resolution);
  const VF tp = hn::Mul(hn::Add(hn::Mul(p, inv), one), half), tq = hn::Mul(hn::Add(hn::Mul(q, inv), one), half);
  const VF fp = hn::Floor(tp), fq = hn::Floor(tq);
  const VF eps = hn::Set(df, 8 * resolution * kUnitRoundoff), near1 = hn::Sub(one, eps);
  const VF rp = hn::Sub(tp, fp), rq = hn::Sub(tq, fq);
  defer = hn::Or(defer, hn::Or(hn::Or(hn::Lt(rp, eps), hn::Gt(rp, near1)), hn::Or(hn::Lt(rq, eps), hn::Gt(rq, near1))));
  const VF top = hn::Set(df, resolution - 1);
  const VI i = hn::ConvertTo(di, hn::Min(hn::Max(fp, zero), top));
  const VI j = hn::ConvertTo(di, hn::Min(hn::Max(fq, zero), top));
  const VI r = hn::Set(di, static_cast<std::int32_t>(resolution));
  return hn::Add(hn::Mul(hn::Add(hn::Mul(face, r), i), r), j);
}

// ---- row loads -------------------------------------------------------------------

#undef NORMPACK_ROW_LOADS  // defined anew for each target
#if HWY_ARCH_X86 && HWY_TARGET != HWY_SCALAR && HWY_TARGET != HWY_EMU128
#define NORMPACK_ROW_LOADS 1
// The 4 x 4 transpose inside each 128-bit block of g[0..3] (block m of
// g[q] one lane's row: lane 4 m + q), leaving component a of the rows in
// out[a], in lane order (a < kComponents).
template <int kComponents, class DFT = DF32>
HWY_INLINE void TransposeBlocks(const VF g[4], VF* out) {
  const DFT df;
  const hn::Repartition<double, DFT> dd;
  const auto t0 = hn::BitCast(dd, hn::InterleaveLower(df, g[0], g[1]));
  const auto t1 = hn::BitCast(dd, hn::InterleaveLower(df, g[2], g[3]));
  const auto t2 = hn::BitCast(dd, hn::InterleaveUpper(df, g[0], g[1]));
  const auto t3 = hn::BitCast(dd, hn::InterleaveUpper(df, g[2], g[3]));
  out[0] = hn::BitCast(df, hn::InterleaveLower(dd, t0, t1));
  out[1] = hn::BitCast(df, hn::InterleaveUpper(dd, t0, t1));
  out[2] = hn::BitCast(df, hn::InterleaveLower(dd, t2, t3));
  if constexpr (kComponents == 4) out[3] = hn::BitCast(df, hn::InterleaveUpper(dd, t2, t3));
}

// kRows 16-byte rows per lane, at rows + 2^kShift index + 4 s (s < kRows),
// as vectors out[kComponents s + a], a < kComponents of each row's four
// floats (3: x, y, z, the pad dropped): each lane's row loaded whole, lane
// 4 m + q into block m of register q, then a 4 x 4 transpose inside each
// 128-bit block leaves the components in lane order. Data movement only
// (the floats a gather would give), and on AVX2 and AVX-512 a fraction of
// the gathers' cost. The power-of-two stride lets one vector shift scale
// every lane's offset, and unsigned offsets widen for free, so that each row
// address is one extract and an addressing mode (a quarter fewer
// instructions in the AVX2 barycentric decode loop than a 96-byte stride).
// DFT is a template parameter so that `if constexpr` discards the other
// widths.
template <int kShift, int kRows = 3, int kComponents = 3, class DFT = DF32>
HWY_INLINE void LoadRows(const float* rows, VI index, VF* out) {
  const DFT df;
  constexpr std::size_t N = hn::MaxLanes(df);
  static_assert(N % 4 == 0 && N <= 16 && kShift >= 4 && kRows <= (1 << (kShift - 2)) && kComponents <= 4);
  alignas(64) std::uint32_t r[N];
  hn::Store(hn::BitCast(hn::RebindToUnsigned<DI32F>(), hn::ShiftLeft<kShift>(index)),
            hn::RebindToUnsigned<DI32F>(), r);
  if constexpr (N == 16) {  // AVX-512 only
#if HWY_TARGET <= HWY_AVX3
    // On AVX-512 each lane's four rows are one 64-byte load (so 16 floats
    // from a lane's first row must be readable: face_rows and corners4 have
    // them, 64-byte aligned), and block s of lanes q, 4 + q, 8 + q, 12 + q
    // meet in two block shuffles (rows s and s + 1 of two lanes, then row s
    // of four): 16 loads and 28 shuffles where the rows one by one take 48
    // loads, 36 of them inserts (faster in the dense decode and the
    // barycentric encode, and faster again with the rows 64-byte aligned;
    // docs/performance.md).
    static_assert(kRows <= 4, "one 64-byte load holds four rows");
    VF whole[16];
    for (std::size_t l = 0; l < 16; ++l) whole[l] = hn::LoadU(df, rows + r[l]);
    VF g[4][4];
    for (std::size_t q = 0; q < 4; ++q) {
      const __m512 a = whole[q].raw, b = whole[4 + q].raw, c = whole[8 + q].raw, e = whole[12 + q].raw;
      const __m512 lo_ab = _mm512_shuffle_f32x4(a, b, _MM_SHUFFLE(1, 0, 1, 0)),
                   lo_ce = _mm512_shuffle_f32x4(c, e, _MM_SHUFFLE(1, 0, 1, 0));
      g[0][q] = VF{_mm512_shuffle_f32x4(lo_ab, lo_ce, _MM_SHUFFLE(2, 0, 2, 0))};
      if constexpr (kRows > 1) g[1][q] = VF{_mm512_shuffle_f32x4(lo_ab, lo_ce, _MM_SHUFFLE(3, 1, 3, 1))};
      if constexpr (kRows > 2) {
        const __m512 hi_ab = _mm512_shuffle_f32x4(a, b, _MM_SHUFFLE(3, 2, 3, 2)),
                     hi_ce = _mm512_shuffle_f32x4(c, e, _MM_SHUFFLE(3, 2, 3, 2));
        g[2][q] = VF{_mm512_shuffle_f32x4(hi_ab, hi_ce, _MM_SHUFFLE(2, 0, 2, 0))};
        if constexpr (kRows > 3) g[3][q] = VF{_mm512_shuffle_f32x4(hi_ab, hi_ce, _MM_SHUFFLE(3, 1, 3, 1))};
      }
    }
    for (int s = 0; s < kRows; ++s) TransposeBlocks<kComponents, DFT>(g[s], out + kComponents * s);
#else
    static_assert(N != 16, "16 float lanes are AVX-512's");
#endif
  } else {
    for (int s = 0; s < kRows; ++s) {
      VF g[4];
      for (std::size_t q = 0; q < 4; ++q) {
        const auto row = [&](std::size_t m) { return hn::LoadU(hn::Full128<float>(), rows + r[4 * m + q] + 4 * s); };
        if constexpr (N == 4) {
          g[q] = row(0);
        } else {
          g[q] = hn::Combine(df, row(1), row(0));
        }
      }
      TransposeBlocks<kComponents, DFT>(g, out + kComponents * s);
    }
  }
}
#endif

// The defer masks a pass stored (as all-ones or zero lanes) for the next.
HWY_INLINE MF LoadDefers(const std::int32_t* defers) {
  return hn::RebindMask(DF32(), hn::MaskFromVec(hn::Load(DI32F(), defers)));
}

// ---- the barycentric tables' per-face floats ------------------------------------

// Per-face quantities by face index: on AVX-512, when there are at most 64
// faces, two two-table permutes and a blend from the column itself (it
// stays in L1), which costs a fraction of a 16-lane gather; else a gather.
HWY_INLINE VF FaceValue(const float* column, VI face, bool small) {
#if HWY_TARGET <= HWY_AVX3
  if (small) {
    const __m512 lo = _mm512_permutex2var_ps(_mm512_loadu_ps(column), face.raw, _mm512_loadu_ps(column + 16));
    const __m512 hi = _mm512_permutex2var_ps(_mm512_loadu_ps(column + 32), face.raw, _mm512_loadu_ps(column + 48));
    const __mmask16 upper = _mm512_test_epi32_mask(face.raw, _mm512_set1_epi32(32));
    return VF{_mm512_mask_blend_ps(upper, lo, hi)};
  }
#endif
  (void)small;
  return hn::GatherIndex(DF32(), column, face);
}

// Nine per-face floats of each lane's face: the columns first, first + 1,
// ... (FaceValue), or the same floats as the rows at rows +
// 2^kFaceRowShift f + offset (BarycentricTables::face_rows) where the
// target loads rows, or gathered.
template <bool kPermute>
HWY_INLINE void FaceValues(const float* const* column, const float* rows, VI face, VF out[9]) {
#ifdef NORMPACK_ROW_LOADS
  if constexpr (!kPermute) return LoadRows<kFaceRowShift>(rows, face, out);
#endif
  (void)rows;
  for (int q = 0; q < 9; ++q) out[q] = FaceValue(column[q], face, kPermute);
}

// The float lattice point p = (w0 v0 + w1 v1) + w2 v2 of each lane, in the
// order of float_lattice_point (lattice_decode.hpp), which the encoder's error
// bounds (BarycentricTables::sine_delta_u) and the decoders' bits rest on.
HWY_INLINE void CornerSum(VF w0, VF w1, VF w2, const VF corner[9], VF p[3]) {
  for (int a = 0; a < 3; ++a)
    p[a] = hn::Add(hn::Add(hn::Mul(w0, corner[a]), hn::Mul(w1, corner[3 + a])), hn::Mul(w2, corner[6 + a]));
}

}  // namespace HWY_NAMESPACE
}  // namespace normpack::simd
HWY_AFTER_NAMESPACE();

#endif  // NORMPACK_KERNELS_SIMD_PRIMITIVES_INL_H_

