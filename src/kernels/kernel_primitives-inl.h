// What the per-target kernel files (paper_simd.cpp, octahedral_simd.cpp)
// share, for every Highway target: included by each after hwy/highway.h, as
// Highway's -inl.h headers are (the guard below toggles once per target).
// - Defer, for masks of any lane type.
// - Exact repeats in double: unit_direction (LoadUnit).
// - Float filters: NormalizeF, Chord2F, ClearlyNearer, ClearlyNearerRatio.
//
// The float kernels decide in single precision, 16 lanes on AVX-512, and
// keep a decision only when its rounding cannot have changed it: every
// quantity compared carries a proven error bound, and a lane whose decision
// lies within that bound of a boundary is deferred to the double reference.
// So the codes are the reference's, on every target, and the float path
// only decides which lanes need the reference.
#if defined(NORMPACK_CODECS_KERNEL_PRIMITIVES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef NORMPACK_CODECS_KERNEL_PRIMITIVES_INL_H_
#undef NORMPACK_CODECS_KERNEL_PRIMITIVES_INL_H_
#else
#define NORMPACK_CODECS_KERNEL_PRIMITIVES_INL_H_
#endif

#include <cstddef>
#include <cstdint>
#include <hwy/highway.h>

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
// vector cost more than the rest of the test on Zen 3): g = s - b - m2 > 0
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

}  // namespace HWY_NAMESPACE
}  // namespace normpack::simd
HWY_AFTER_NAMESPACE();

#endif  // NORMPACK_CODECS_KERNEL_PRIMITIVES_INL_H_
