// What the per-target kernel files (paper_simd.cpp, octahedral_simd.cpp)
// share, for every Highway target: included by each after hwy/highway.h, as
// Highway's -inl.h headers are (the guard below toggles once per target).
// - Defer, for masks of any lane type.
// - Exact repeats in double: unit_direction (LoadUnit).
// - Float filters: NormalizeF, Chord2F, ClearlyNearer.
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
HWY_INLINE MF ClearlyNearer(VF b, VF s, float delta = 16 * kUnitRoundoff, float slack = 1e-14f) {
  const DF32 df;
  const VF margin = hn::Add(hn::Add(hn::Mul(hn::Set(df, 2 * delta), hn::Add(hn::Sqrt(b), hn::Sqrt(s))),
                                    hn::Mul(hn::Set(df, 4 * kUnitRoundoff), hn::Add(b, s))),
                            hn::Set(df, 6 * delta * delta + slack));
  return hn::Gt(hn::Sub(s, b), margin);
}

}  // namespace HWY_NAMESPACE
}  // namespace normpack::simd
HWY_AFTER_NAMESPACE();

#endif  // NORMPACK_CODECS_KERNEL_PRIMITIVES_INL_H_
